"""The bell's geometry, marker layout and muscle loads (docs/design.md, physics parameters)."""

import numpy as np
import pytest

from jellymission.swimmer.actions import FORCES, Action
from jellymission.swimmer.bell import DS_REF, Bell, BellParameters


@pytest.mark.parametrize("h, markers, muscle", [(0.003125, 159, 19), (0.00625, 81, 10), (0.0015625, 317, 38)])
def test_marker_count_spacing_and_muscles(h, markers, muscle):
    bell = Bell(h, (0.8, 0.8))
    p = bell.points
    assert len(p) == markers
    spacing = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert spacing.max() <= h / 2 + 1e-12 and spacing.min() > 0.98 * h / 2  # 79/80 h/2 on d0/16
    assert len(bell.left_muscle) == len(bell.right_muscle) == muscle
    assert bell.left_muscle[0] == 0 and bell.right_muscle[-1] == markers - 1  # next to the tips


def test_bell_is_a_tenth_wide_and_tall_and_symmetric():
    bell = Bell(0.003125, (0.8, 0.8))
    p = bell.points - bell.centre()
    assert np.ptp(p[:, 0]) == pytest.approx(0.1, abs=1e-3)
    assert np.ptp(p[:, 1]) == pytest.approx(0.1, abs=2e-3)  # tips stop 0.6 ds short of the cut
    assert np.allclose(p[::-1, 0], -p[:, 0]) and np.allclose(p[::-1, 1], p[:, 1])


def test_placement_heading_and_centre():
    bell = Bell(0.00625, (0.5, 0.7), heading=np.radians(30))
    assert np.allclose(bell.centre(), (0.5, 0.7))
    assert np.degrees(bell.heading()) == pytest.approx(30.0)
    left, apex, right = bell.key_points()
    assert np.linalg.norm(apex - bell.centre()) > np.linalg.norm(left - right) / 4


def test_muscle_load_is_the_authors_on_d0_32_and_the_same_density_elsewhere():
    arc = {}
    for h in (0.003125, 0.00625, 0.0015625):
        bell = Bell(h, (0.8, 0.8), params=BellParameters(force_scale=1.0))
        bell.set_forces(*FORCES[Action.RIGHT])
        m = len(bell.left_muscle)
        amp = bell.body.loads.amplitude
        # from the tip: arc position of every loaded marker, and the load's total and centroid
        s = np.arange(m) * bell.ds
        arc[h] = (amp[:m].sum(), np.dot(amp[:m], s) / amp[:m].sum(), amp[m:].sum())
        assert np.allclose(amp[m:][::-1] / 0.003, amp[:m] / 0.001)  # mirror layout, right side stronger
    assert arc[0.003125][0] == pytest.approx(19 * 0.001)  # 19 markers of 0.001 each, as the authors
    for h in (0.00625, 0.0015625):
        assert arc[h][0] == pytest.approx(arc[0.003125][0], rel=1e-12)
        assert arc[h][2] == pytest.approx(19 * 0.003, rel=1e-12)
        assert arc[h][1] == pytest.approx(arc[0.003125][1], abs=0.02 * DS_REF)
    assert DS_REF == pytest.approx(0.1 / 64)


def test_bell_arc_is_the_same_on_every_grid():
    # placed by their mass centres, which differ in the last digits, so compare tips to apex
    tips = [k - k[1] for k in (Bell(h, (0.8, 0.8)).key_points() for h in (0.00625, 0.003125, 0.0015625))]
    for t in tips[1:]:
        assert np.allclose(t, tips[0], atol=1e-9)


def test_outer_face_normals_point_away_from_the_cavity():
    bell = Bell(0.00625, (0.8, 0.8))
    pts, normals, lengths = bell.outer_face(0.01)
    apex = bell.n_half
    assert normals[apex] == pytest.approx([0.0, 1.0], abs=1e-6)
    assert lengths.sum() == pytest.approx(np.sum(np.linalg.norm(np.diff(bell.points, axis=0), axis=1)))


@pytest.mark.parametrize("kwargs, field", [({"muscle_direction": "sideways"}, "muscle_direction"),
                                           ({"bending": -1.0}, "bending"), ({"force_scale": 0.0}, "force_scale")])
def test_bad_bell_parameters_are_named(kwargs, field):
    from jellymission.errors import ConfigError

    with pytest.raises(ConfigError, match=field):
        BellParameters(**kwargs)
