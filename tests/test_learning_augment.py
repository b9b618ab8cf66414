"""Augmentation from raw rows: the mirror (an involution, consistent with the states, and what the solver
itself does for the mirrored actions), target relabelling and the transitions built from them."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from jellymission.learning import augment, dataset
from jellymission.swimmer.state import COL, RewardConstants, states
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
    expected = augment.mirror_states(states(rows, target, kind, sensor), kind)
    theta = 9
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
    t = augment.build(episodes, "force15", "pressure_skin", relabels=3, mirror=True, seed=1)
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
