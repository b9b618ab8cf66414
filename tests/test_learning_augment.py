"""Augmentation from raw rows: the mirror (an involution, consistent with the states, and what the solver
itself does for the mirrored actions), target relabelling and the transitions built from them."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from jellymission.learning import augment, dataset
from jellymission.swimmer.state import COL, RewardConstants, S, mirror_states, states
from jellymission.swimmer.swimmer import FlowParameters, Swimmer

SAMPLE = Path(__file__).parent / "data" / "campaign_sample.h5"


@pytest.fixture(scope="module")
def sample():
    return dataset.load(SAMPLE)


def test_mirror_twice_is_identity(sample):
    for e in sample.episodes:
        assert np.array_equal(augment.mirror_rows(augment.mirror_rows(e.rows)), e.rows)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(episode=st.integers(0, 5), tx=st.floats(-0.5, 0.5), ty=st.floats(-0.5, 0.5),
       kind=st.sampled_from(["force15", "baseline12"]), sensor=st.sampled_from(["lagrangian", "pressure_skin"]))
def test_states_of_mirrored_rows_are_mirrored_states(sample, episode, tx, ty, kind, sensor):
    assume(np.hypot(tx, ty) > 1e-6)  # a target on the centre itself has no direction, so no theta
    rows = sample.episodes[episode].rows
    target = rows[len(rows) // 2, [COL["centre_x"], COL["centre_y"]]] + (tx, ty)
    mirrored = states(augment.mirror_rows(rows), augment.mirror_point(target), kind, sensor)
    expected = mirror_states(states(rows, target, kind, sensor), kind)
    theta = S["theta"]
    # theta = +-pi is one angle with two names; compare it modulo 2 pi
    d = mirrored - expected
    d[:, theta] = (d[:, theta] + np.pi) % (2 * np.pi) - np.pi
    assert np.allclose(d, 0, atol=1e-12)


def test_mirror_swaps_turns_and_flips_torque(sample):
    rows = sample.episodes[0].rows
    m = augment.mirror_rows(rows)
    a, b = rows[:, COL["chosen"]].astype(int), m[:, COL["chosen"]].astype(int)
    assert np.array_equal(b, np.array([0, 2, 1, 3])[a])
    assert np.array_equal(m[:, COL["skin_m"]], -rows[:, COL["skin_m"]])
    assert np.array_equal(m[:, COL["skin_fy"]], rows[:, COL["skin_fy"]])


def test_solver_turns_the_mirror_way():
    """A2 from the box's axis is the mirror image of A1, on the real solver (d0/8, 0.8 box)."""
    flow = FlowParameters(resolution=8, box=0.8, stepping="fast")
    runs = {}
    for action in (1, 2):
        swimmer = Swimmer((0.4, 0.35), np.pi / 2, flow)
        rows = [swimmer.record_now().as_row()] + [swimmer.decide(action).as_row() for _ in range(4)]
        runs[action] = np.array(rows)
    mirrored = augment.mirror_rows(runs[1], about=0.4)
    assert abs(runs[1][-1, COL["lag_m"]]) > 0 or abs(runs[1][1, COL["lag_m"]]) > 0
    assert np.allclose(mirrored[:, 4:12], runs[2][:, 4:12], atol=1e-9)  # key points and centre
    assert np.array_equal(mirrored[:, 2:4], runs[2][:, 2:4])
    scale = np.abs(runs[2][:, 12:]).max(axis=0) + 1e-30
    assert np.all(np.abs(mirrored[:, 12:] - runs[2][:, 12:]) <= 1e-6 * scale + 1e-15)


def test_relabelled_targets_lie_about_the_path(sample):
    rows = sample.episodes[1].rows
    targets = augment.relabel_targets(rows, 200, np.random.default_rng(0))
    centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
    nearest = np.abs(targets[:, None, :] - centres[None]).max(axis=2).min(axis=1)
    assert nearest.max() <= 0.5 and targets.std(axis=0).min() > 0.2


def test_transitions_count_cut_at_arrival_and_free_flags(sample):
    episodes = [e.rows for e in sample.episodes]
    t = augment.build(episodes, "force15", "pressure_skin", augment.Augmentation(relabels=3, seed=1))
    assert len(t) <= 3 * 2 * sample.decisions and t.s.shape == (len(t), 15) and t.s2.shape == t.s.shape
    assert np.all(np.isfinite(t.s)) and np.all(np.isfinite(t.r))
    # only decisions of quarter 0 matter, and a state's last entry is the quarter it decides in
    assert np.array_equal(t.free, t.s[:, -1] != 0)
    # a target on the path at a row: the episode is cut right there, ending done
    rows = episodes[0]
    k = 10
    target = rows[k, [COL["centre_x"], COL["centre_y"]]]
    one = augment.episode_transitions(rows, target, "baseline12", "lagrangian", RewardConstants())
    assert len(one) <= k and one.done[-1] and not one.done[:-1].any()
    # consecutive transitions chain: the next state of one is the state of the next
    assert np.array_equal(one.s2[:-1], one.s[1:])


def test_rotation_turns_vectors_and_keeps_invariants(sample):
    rows = sample.episodes[2].rows
    angle = 0.7
    back = augment.rotate_rows(augment.rotate_rows(rows, angle), -angle)
    assert np.allclose(back, rows, atol=1e-12)
    target = rows[len(rows) // 2, [COL["centre_x"], COL["centre_y"]]] + (0.2, -0.1)
    s = states(rows, target, "force15", "pressure_skin")
    turned = states(augment.rotate_rows(rows, angle), augment.rotate_point(target, angle), "force15", "pressure_skin")
    # d, theta, Omega, the torque and the quarter do not change
    keep = [8, 9, 10, 13, 14]
    assert np.allclose(turned[:, keep], s[:, keep], atol=1e-10)
    c, si = np.cos(angle), np.sin(angle)
    for x, y in ((0, 1), (2, 3), (4, 5), (6, 7), (11, 12)):  # key points, velocity, force
        assert np.allclose(turned[:, x], c * s[:, x] - si * s[:, y], atol=1e-12)
        assert np.allclose(turned[:, y], si * s[:, x] + c * s[:, y], atol=1e-12)


def test_solver_agrees_with_a_quarter_turn():
    """A quarter turn about the box centre maps the square grid onto itself, so the solver must give the
    rotated episode to round-off: a check that rotate_rows turns what the solver turns (d0/8, 0.8 box)."""
    flow = FlowParameters(resolution=8, box=0.8, stepping="fast")
    runs = []
    for centre, heading in (((0.4, 0.35), np.pi / 2), ((0.45, 0.4), np.pi)):
        swimmer = Swimmer(centre, heading, flow)
        runs.append(np.array([swimmer.record_now().as_row()] + [swimmer.decide(1).as_row() for _ in range(4)]))
    turned = augment.rotate_rows(runs[0] - _offset(0.4), np.pi / 2) + _offset(0.4)
    assert np.allclose(turned[:, 4:12], runs[1][:, 4:12], atol=1e-9)  # key points and centre
    scale = np.abs(runs[1][:, 12:]).max(axis=0) + 1e-30
    assert np.all(np.abs(turned[:, 12:] - runs[1][:, 12:]) <= 1e-6 * scale + 1e-15)


def _offset(c: float) -> np.ndarray:
    """A row-shaped shift of every position by (c, c), forces and the rest untouched."""
    o = np.zeros(len(COL))
    for name in ("centre_x", "centre_y", "apex_x", "apex_y", "left_x", "left_y", "right_x", "right_y"):
        o[COL[name]] = c
    return o


def test_pilot_view_caps_distance_and_keeps_the_targets_progress(sample):
    rows = sample.episodes[0].rows
    far = rows[0, [COL["centre_x"], COL["centre_y"]]] + (1.0, 0.3)
    plain = augment.episode_transitions(rows, far, "force15", "lagrangian")
    piloted = augment.episode_transitions(rows, far, "force15", "lagrangian", pilot_radius=0.4)
    assert np.all(plain.s[:, 8] > 0.4) and np.all(piloted.s[:, 8] == 0.4)
    other = [i for i in range(15) if i != 8]
    assert np.array_equal(piloted.s[:, other], plain.s[:, other])
    # the reward's distance part is -B min(d, R); heading and progress are the target's
    assert np.allclose(piloted.r - plain.r, RewardConstants().b * (plain.s2[:, 8] - 0.4))
    # a target within the radius all along is seen as itself
    near = rows[len(rows) // 2, [COL["centre_x"], COL["centre_y"]]] + (0.05, 0.0)
    a = augment.episode_transitions(rows, near, "baseline12", "lagrangian")
    b = augment.episode_transitions(rows, near, "baseline12", "lagrangian", pilot_radius=10.0)
    assert np.array_equal(a.s, b.s) and np.array_equal(a.r, b.r)


def test_rotation_is_seeded(sample):
    episodes = [e.rows for e in sample.episodes]
    a = augment.build(episodes, "force15", "pressure_skin", augment.Augmentation(relabels=2, rotate=True, seed=3))
    b = augment.build(episodes, "force15", "pressure_skin", augment.Augmentation(relabels=2, rotate=True, seed=3))
    plain = augment.build(episodes, "force15", "pressure_skin", augment.Augmentation(relabels=2, rotate=False, seed=3))
    assert np.array_equal(a.s, b.s)
    # the rotation draws come from the same stream as the targets, so the two differ from the first on
    assert a.s.shape != plain.s.shape or not np.allclose(a.s[:, :8], plain.s[:, :8])
    # rotating leaves the reward (it depends on d, theta and progress only) and the actions alone
    one = episodes[0]
    target = one[3, [COL["centre_x"], COL["centre_y"]]] + (0.3, 0.1)
    p = augment.episode_transitions(one, target, "force15", "pressure_skin")
    q = augment.episode_transitions(augment.rotate_rows(one, 2.0), augment.rotate_point(target, 2.0), "force15",
                                    "pressure_skin")
    assert np.allclose(p.r, q.r, atol=1e-9) and np.array_equal(p.a, q.a) and np.array_equal(p.done, q.done)
