"""The period map (learning/period_map.py) and the mpc controller (learning/mpc.py), on the campaign sample."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import torch

from jellymission.controllers import load as load_controller
from jellymission.controllers import period_map as pm
from jellymission.controllers.heading import HeadingController
from jellymission.controllers.mpc import MPCController, Search, load_mpc, save_mpc
from jellymission.controllers.polyline import Polyline
from jellymission.errors import ConfigError
from jellymission.learning import fit_map
from jellymission.learning.augment import mirror_rows
from jellymission.learning.campaign import nearest_boundary
from jellymission.learning.dataset import load
from jellymission.scales import D0
from jellymission.swimmer.state import COL, axis_angle

SAMPLE = Path(__file__).parent / "data" / "campaign_sample.h5"


@pytest.fixture(scope="module")
def episodes():
    return [e.rows for e in load(SAMPLE).episodes]


@pytest.fixture(scope="module")
def fitted(episodes):
    torch.set_num_threads(1)
    return fit_map.fit(episodes, pm.MapConfig(members=2, steps=1500, hidden=32, holdout=0.34, seed=3))


def test_periods_add_up_to_the_episode(episodes):
    """Summing the periods' turns and their body-frame steps gives back the axis angle and centre of the
    last whole period's end: the frame bookkeeping is exact."""
    for rows in episodes:
        table = pm.periods(rows)
        ends = np.flatnonzero(rows[:, COL["quarter"]] == 3)[: len(table) + 1]
        psi = axis_angle(rows[ends[:1]])[0]
        centre = rows[ends[0], [COL["centre_x"], COL["centre_y"]]].copy()
        for dpsi, forward, sideways, _ in table:
            centre += forward * np.array([np.cos(psi), np.sin(psi)]) + sideways * np.array([-np.sin(psi), np.cos(psi)])
            psi += dpsi
        end = rows[ends[-1]]
        assert np.allclose(centre, end[[COL["centre_x"], COL["centre_y"]]], atol=1e-12)
        assert np.isclose(np.angle(np.exp(1j * (psi - axis_angle(end[None])[0]))), 0, atol=1e-12)
        assert np.array_equal(table[:, 3], rows[ends[:-1] + 1, COL["action"]])


def test_mirrored_rows_give_mirrored_periods(episodes):
    for rows in episodes:
        assert np.allclose(pm.periods(mirror_rows(rows)), pm.mirror_periods(pm.periods(rows)), atol=1e-12)


def test_a_repeated_first_row_is_one_period_end(episodes):
    rows = episodes[0]
    assert np.array_equal(pm.periods(np.vstack([rows[:1], rows])), pm.periods(rows))


def test_the_map_fits_and_is_exactly_symmetric(fitted, episodes):
    tables = [pm.periods(r) for r in episodes]
    x, y, _ = fit_map.samples(tables, fitted.config.history, mirror=False)
    residual = y - fitted.predict(x)
    assert np.all(1 - residual.var(0) / y.var(0) > 0.8)  # turn, forward and sideways travel
    xm, ym, _ = fit_map.samples([pm.mirror_periods(t) for t in tables], fitted.config.history, mirror=False)
    assert np.allclose(fitted.predict(xm), fitted.predict(x) * [-1, 1, -1], atol=1e-6)
    assert set(fitted.card["held_out"]) == {"held_out_episodes", "r2", "rollout", "rollout_12"}


def test_with_no_free_period_it_is_the_heading_rule(fitted, episodes):
    rule, mpc = HeadingController(), MPCController(fitted, Search(free=0))
    rng = np.random.default_rng(0)
    checked = 0
    for rows in episodes:
        target = rows[0, [COL["centre_x"], COL["centre_y"]]] + rng.uniform(-0.5, 0.5, 2)
        for k in range(1, len(rows)):
            if (rows[k, COL["quarter"]] + 1) % 4 == 0:
                path = np.array([rows[k, [COL["centre_x"], COL["centre_y"]]], target])
                assert mpc.act(rows[: k + 1], target, path) == rule.act(rows[: k + 1], target)
                checked += 1
    assert checked > 40
    # without a path, the straight line to the pilot stands for it
    rows = episodes[0][:5]
    line = np.array([rows[-1, [COL["centre_x"], COL["centre_y"]]], target])
    assert mpc.act(rows, target) == mpc.act(rows, target, line)


def test_it_holds_the_stroke_between_choices(fitted, episodes):
    mpc = MPCController(fitted, Search(free=2))
    rows = episodes[1]
    for k in range(1, len(rows)):
        quarter = int(rows[k, COL["quarter"]] + 1) % 4
        if quarter:
            assert mpc.act(rows[: k + 1], np.array([0.5, 0.5])) == rows[k + 1 - quarter, COL["action"]]


def test_a_straight_target_is_swum_at_and_a_side_target_turned_to(fitted, episodes):
    """From a bell swimming straight along +y, a target dead ahead gets A0 and one far to the right A1."""
    mpc = MPCController(fitted, Search(free=2))
    motion = np.tile([0.0, 0.045, 0.0], (fitted.config.history, 1))
    past = np.zeros(fitted.config.history, int)
    centre = np.array([0.8, 0.4])
    for target, action in (([0.8, 0.8], 0), ([1.2, 0.4], 1), ([0.4, 0.4], 2)):
        target = np.array(target)
        assert mpc.choose(motion, past, np.pi / 2, centre, target, np.array([centre, target])) == action


def _starts(mpc, b: int, seed: int):
    """b period ends of bells swimming about a path: motion, past strokes, axis angles, centres, pilots, path."""
    h = mpc.model.config.history
    rng = np.random.default_rng(seed)
    motion = np.tile([0.0, 0.04, 0.0], (b, h, 1)) + rng.normal(0, [0.05, 0.005, 0.003], (b, h, 3))
    past = rng.integers(0, 4, (b, h))
    psi, centre = rng.uniform(-np.pi, np.pi, b), rng.uniform(0.5, 0.9, (b, 2))
    path = np.array([[0.6, 0.6], [1.0, 0.9], [1.1, 1.4]])
    return motion, past, psi, centre, np.repeat(path[1:2], b, axis=0), path


def test_many_bells_choose_as_each_alone():
    """choose_many on a batch of starts gives each the stroke and plan costs choose gives it alone."""
    mpc = load_controller("mpc")
    b = 6
    motion, past, psi, centre, pilot, path = _starts(mpc, b, 4)
    clearance = lambda xy: np.hypot(*(np.atleast_2d(xy) - [0.95, 0.7]).T)  # noqa: E731
    many = mpc.choose_many(motion, past, psi, centre, pilot, path, clearance)
    alone = [mpc.choose(motion[k], past[k], psi[k], centre[k], pilot[k], path, clearance) for k in range(b)]
    assert many.tolist() == alone and len(set(alone)) > 1
    plans = np.vstack([np.full((1, 2), -1), mpc.plans])
    cost, _ = mpc.rollout(motion, past, psi, centre, pilot, plans, path, clearance)
    one, _ = mpc.rollout(motion[2:3], past[2:3], psi[2:3], centre[2:3], pilot[2:3], plans, path, clearance)
    np.testing.assert_allclose(cost[2], one[0], rtol=1e-10)


def test_path_projection():
    route = Polyline(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]))
    along, off = route.project(np.array([[0.5, 0.2], [1.3, 1.0], [-1.0, 0.0], [2.0, 3.0]]))
    assert np.allclose(along, [0.5, 2.0, 0.0, 3.0]) and np.allclose(off, [0.2, 0.3, 1.0, np.sqrt(2)])
    assert np.allclose(route.at(np.array([0.25, 1.5, 9.0])), [[0.25, 0], [1, 0.5], [1, 2]])
    # a window of arc length keeps the projection off the path's far parts
    along, _ = route.project(np.array([[0.9, 0.1]]), low=1.2, high=3.0)
    assert along[0] > 1.0


def test_files_round_trip_and_resolve(fitted, tmp_path, episodes):
    path = save_mpc(tmp_path / "m.pt", fitted, Search(horizon=6, free=1))
    controller = load_controller(str(path))
    assert isinstance(controller, MPCController) and controller.search == Search(horizon=6, free=1)
    x, _, _ = fit_map.samples([pm.periods(episodes[0])], fitted.config.history, mirror=False)
    assert np.array_equal(controller.model.predict(x), fitted.predict(x))
    assert isinstance(load_mpc(path), MPCController)
    torch.save({"format": "something else"}, tmp_path / "other.pt")
    with pytest.raises(ConfigError, match="other.pt"):
        load_mpc(tmp_path / "other.pt")
    with pytest.raises(ConfigError, match="horizon"):
        Search(horizon=0)


def test_fit_map_command(tmp_path, capsys):
    from jellymission.cli import main

    out = tmp_path / "m.pt"
    args = ["fit-map", str(SAMPLE), "--out", str(out), "--map.members", "1", "--map.steps", "100", "--map.unroll", "3"]
    assert main(args) == 0
    assert "held out: R^2" in capsys.readouterr().out
    controller = load_controller(str(out))
    assert controller.model.config.unroll == 3 and controller.search.horizon == 24
    assert (tmp_path / "m.json").exists()
    assert main(["fit-map", str(SAMPLE), "--out", str(tmp_path / "m.txt")]) == 2
    assert main(["fit-map", str(SAMPLE), "--out", str(tmp_path / "n.pt"), "--map.history", "0"]) == 2
    assert "history" in capsys.readouterr().err and not (tmp_path / "n.pt").exists()


def test_the_shipped_mpc_swims_at_a_target_ahead_and_turns_to_one_aside():
    """The shipped map and search: from a bell swimming straight along +y, a path straight ahead gets A0,
    one to the right A1 (clockwise) and one to the left A2; a seen obstacle on the side of the turn delays it."""
    mpc = load_controller("mpc")
    assert isinstance(mpc, MPCController) and mpc.follows_path and mpc.name == "mpc"
    h = mpc.model.config.history
    motion, past = np.tile([0.0, 0.045, 0.0], (h, 1)), np.zeros(h, int)
    centre = np.array([0.8, 0.4])
    for target, action in (([0.8, 1.2], 0), ([1.2, 0.4], 1), ([0.4, 0.4], 2)):
        target = np.array(target)
        assert mpc.choose(motion, past, np.pi / 2, centre, target, np.array([centre, target])) == action
    # a path a little to the right: turn right, unless a seen rock lies right ahead; mirrored, the same
    for target, rock, turn in (([1.0, 1.2], [0.86, 0.6], 1), ([0.6, 1.2], [0.74, 0.6], 2)):
        target, rock, path = np.array(target), np.array(rock), np.array([centre, target])
        clearance = lambda xy, rock=rock: np.hypot(*(np.atleast_2d(xy) - rock).T)  # noqa: E731
        assert mpc.choose(motion, past, np.pi / 2, centre, target, path) == turn
        assert mpc.choose(motion, past, np.pi / 2, centre, target, path, clearance) == 0



def test_the_shipped_map_predicts_periods_it_never_saw(episodes):
    """The shipped map on the test sample's episodes (tests/data, collected apart from the map's datasets):
    one period's turn and travel explained to R^2 > 0.9, computed here, not read from its card."""
    mpc = load_controller("mpc")
    x, y, _ = fit_map.samples([pm.periods(r) for r in episodes], mpc.model.config.history, mirror=False)
    residual = y - mpc.model.predict(x)
    assert len(y) > 40 and np.all(1 - residual.var(0) / y.var(0) > 0.9)


def test_what_lies_beyond_the_target_is_not_priced_once_a_plan_arrives():
    """A target straight ahead with a priced band (a box edge, say) just beyond it: the plans swim through
    the target before they reach the band, so the choice stays A0; the arrival is on a period's chord,
    not only at its end."""
    from jellymission.controllers.polyline import gap_to_segment

    assert gap_to_segment(np.array([0.0, 0.05]), np.array([[-1.0, 0.0]]), np.array([[1.0, 0.0]]))[0] == pytest.approx(0.05)
    assert gap_to_segment(np.array([2.0, 0.0]), np.array([[-1.0, 0.0]]), np.array([[1.0, 0.0]]))[0] == pytest.approx(1.0)
    mpc = load_controller("mpc")
    h = mpc.model.config.history
    motion, past = np.tile([0.0, 0.045, 0.0], (h, 1)), np.zeros(h, int)
    centre, target = np.array([0.8, 0.4]), np.array([0.8, 0.5])
    # priced for ever after (as before), the swim through turned aside at once (A1) to keep off the band
    for edge in (0.62, 0.65, 0.7):
        band = lambda xy, edge=edge: np.where(np.atleast_2d(xy)[:, 1] > edge, 0.0, 1.0)  # noqa: E731
        assert mpc.choose(motion, past, np.pi / 2, centre, target, np.array([centre, target]), band) == 0


@pytest.fixture(scope="module")
def walled(episodes):
    """A map with walls fitted on the sample's episodes and their worlds."""
    torch.set_num_threads(1)
    worlds = [e.world for e in load(SAMPLE).episodes]
    config = pm.MapConfig(members=2, steps=600, hidden=32, holdout=0.34, seed=3, walls=True)
    return fit_map.fit(episodes, config, nearest=[nearest_boundary(w) for w in worlds]), worlds


def test_the_wall_inputs_point_at_the_wall_in_the_bells_frame(episodes):
    """Beside a straight wall the nearest boundary point lies along the wall's normal from the bell; turned
    into the bell's frame and back, the wall inputs give that normal and the bell's distance to the line."""
    for rows, world in zip(episodes, [e.world for e in load(SAMPLE).episodes]):
        inputs = pm.wall_periods(rows, nearest_boundary(world))
        ends = pm.period_ends(rows)[:-1]
        if world["kind"] != "wall":
            assert world["kind"] == "cylinder" or not inputs.any()
            continue
        a, b = np.array(world["wall"])
        normal = np.array([-(b - a)[1], (b - a)[0]]) / np.hypot(*(b - a))
        centre = rows[ends][:, [COL["centre_x"], COL["centre_y"]]]
        signed = (centre - a) @ normal
        distance = -D0 * np.log(inputs[:, 0])
        assert np.allclose(distance, np.abs(signed), rtol=1e-9)  # the wall runs past every period start
        psi = axis_angle(rows[ends])
        bearing = np.arctan2(inputs[:, 2], inputs[:, 1]) + psi
        towards = -np.sign(signed)[:, None] * normal
        assert np.allclose(np.column_stack([np.cos(bearing), np.sin(bearing)]), towards, atol=1e-9)


def test_a_map_with_walls_is_exactly_symmetric_and_reads_them(walled, episodes):
    model, worlds = walled
    tables = fit_map.tables_of(episodes, [nearest_boundary(w) for w in worlds])
    x, y, _ = fit_map.samples(tables, model.config.history, mirror=False)
    assert x.shape[1] == 3 * 3 + 4 * 4 + 3
    xm, _, _ = fit_map.samples([pm.mirror_periods(t) for t in tables], model.config.history, mirror=False)
    assert np.allclose(model.predict(xm), model.predict(x) * [-1, 1, -1], atol=1e-6)
    assert model.card["held_out"]["within_1_d0"]["periods"] >= 0
    # a wall beside the bell changes what the map predicts; none at all is open water
    moved = x.copy()
    moved[:, -3:] = [np.exp(-0.6), 0.0, np.exp(-0.6)]
    assert not np.allclose(model.predict(moved), model.predict(x))
    with pytest.raises(ConfigError, match="walls"):
        fit_map.fit(episodes, model.config)


def test_mpc_on_a_map_with_walls_asks_where_the_seen_wall_is(walled):
    """The rollouts read the nearest seen boundary point wherever the plan's bell is; told of a wall
    0.6 d0 to the left, the plans cost otherwise than in open water."""
    model, _ = walled
    mpc = MPCController(model, Search(free=2))
    motion = np.tile([0.0, 0.045, 0.0], (model.config.history, 1))
    past = np.zeros(model.config.history, int)
    centre, target = np.array([0.8, 0.4]), np.array([0.8, 1.0])
    plans = np.vstack([np.full((1, 2), -1), mpc.plans])
    asked = []

    def wall(xy):
        asked.append(len(xy))
        return np.column_stack([np.full(len(xy), centre[0] - 0.06), xy[:, 1]])

    start = (motion[None], past[None], np.array([np.pi / 2]), centre[None], target[None], plans, np.array([centre, target]))
    open_cost, _ = mpc.rollout(*start)
    cost, _ = mpc.rollout(*start, nearest=wall)
    assert asked == [len(plans)] * mpc.search.horizon
    assert not np.allclose(cost, open_cost)


def test_a_map_with_sectors_is_exactly_symmetric_reads_them_and_mpc_asks_for_them(episodes):
    """With map.sectors the wall inputs add the nearest boundary distance per sector round the axis: the map
    is exactly left-right symmetric with the sectors reversed in the mirror, what a sector holds changes
    the prediction, and mpc asks a mission's markers for the sectors wherever each plan's bell is."""
    from jellymission.geometry.sensing import NearMarkers

    torch.set_num_threads(1)
    worlds = [e.world for e in load(SAMPLE).episodes]
    config = pm.MapConfig(members=2, steps=300, hidden=32, holdout=0.34, seed=3, walls=True, sectors=4)
    model = fit_map.fit(episodes, config, nearest=[nearest_boundary(w) for w in worlds])
    tables = fit_map.tables_of(episodes, [nearest_boundary(w) for w in worlds], 4)
    assert {t.shape[1] for t in tables} == {4 + 3 + 4}
    x, _, _ = fit_map.samples(tables, model.config.history, mirror=False)
    assert x.shape[1] == 3 * 3 + 4 * 4 + 3 + 4
    walled_rows = x[:, -7] > 0
    assert walled_rows.any() and (x[walled_rows, -4:] > 0).any()
    xm, _, _ = fit_map.samples([pm.mirror_periods(t) for t in tables], model.config.history, mirror=False)
    assert np.allclose(xm[:, -4:], x[:, -4:][:, ::-1])
    assert np.allclose(model.predict(xm), model.predict(x) * [-1, 1, -1], atol=1e-6)
    moved = x.copy()
    moved[:, -4:] = [np.exp(-0.6), 0.0, 0.0, 0.0]
    assert not np.allclose(model.predict(moved), model.predict(x))
    with pytest.raises(ValueError, match="sectors"):
        pm.MapConfig(sectors=4)

    mpc = MPCController(model, Search(free=1, horizon=3))
    asked = []

    class Markers(NearMarkers):
        def sectors(self, xy, psi, count):
            asked.append((len(xy), count))
            return super().sectors(xy, psi, count)

    h = model.config.history
    centre, target = np.array([0.8, 0.4]), np.array([0.8, 1.0])
    wall = Markers(np.column_stack([np.full(40, 0.74), np.linspace(0.2, 1.2, 40)]))
    mpc.choose(np.tile([0.0, 0.045, 0.0], (h, 1)), np.zeros(h, int), np.pi / 2, centre, target,
               np.array([centre, target]), nearest=wall)
    assert asked == [(5, 4)] * 3


def test_the_priced_controller_of_tools_mpc_prices_swims_as_mpc_and_logs_both_prices():
    """tools/mpc_prices.py's controller swims the strokes of the one it wraps; each line's first row is the
    cheapest plan per first stroke, the second the same plans with no clearance, and a wall close by
    makes the two differ."""
    spec = importlib.util.spec_from_file_location("mpc_prices", Path(__file__).resolve().parents[1] / "tools"
                                                  / "mpc_prices.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    mpc = load_controller("mpc")
    priced = tool.PricedMPC(mpc)
    b = 4
    motion, past, psi, centre, pilot, path = _starts(mpc, b, 7)
    clearance = lambda xy: np.hypot(*(np.atleast_2d(xy) - [0.7, 0.7]).T)  # noqa: E731
    swum = priced.choose_many(motion, past, psi, centre, pilot, path, clearance)
    assert swum.tolist() == mpc.choose_many(motion, past, psi, centre, pilot, path, clearance).tolist()
    plans = np.vstack([np.full((1, 2), -1), mpc.plans])
    cost, first = mpc.rollout(motion, past, psi, centre, pilot, plans, path, clearance)
    assert len(priced.lines) == b
    for k, line in enumerate(priced.lines):
        assert line["cost"] == np.round([cost[k][first[k] == a].min() for a in range(4)], 3).tolist()
        assert line["swum"] == tool.STROKES[swum[k]]
    assert any(line["cost"] != line["cost_no_berth"] for line in priced.lines)


def test_a_bell_slower_than_rest_does_not_begin_with_a_drift():
    """Where every move is priced (the berth shrinks with the distance swum) and the pilot is behind, drifting
    is the cheapest first stroke for a bell that travelled 0.02 d0 over its last period: it drifts under the
    default rest (0.001 d0), not under rest = 0.05 d0. A bell that travelled 0.3 d0 is not at rest under
    either, and the two choose alike."""
    mpc = load_controller("mpc")
    h = mpc.model.config.history
    centre, pilot, psi = np.array([0.8, 0.8]), np.array([0.8, 0.4]), np.pi / 2  # the pilot behind the bell
    clearance = lambda xy: 0.1 - np.hypot(*(np.atleast_2d(xy) - centre).T)  # noqa: E731
    strict = MPCController(mpc.model, mpc.search.model_copy(update={"rest": 0.05 * D0}))

    def first(controller, travel):
        motion = np.tile([0.0, travel * D0, 0.0], (h, 1))
        return controller.choose(motion, np.full(h, 3), psi, centre, pilot, np.array([centre, pilot]), clearance)

    assert first(mpc, 0.02) == 3 and first(strict, 0.02) != 3
    assert first(strict, 0.3) == first(mpc, 0.3)


def test_a_controller_whose_berth_is_the_walls_is_handed_the_room_and_others_the_clearance():
    """Controller.steer gives a path-following controller the decision's room (the seen wall's own distance)
    when its berth is measured to the boundary, and the maze's clearance otherwise; mpc takes the setting
    from its search."""
    from jellymission.controllers.base import Controller
    from jellymission.planning.navigator import Decision

    class Keeps(Controller):
        follows_path = True

        def act(self, rows, target, path=None, clearance=None, nearest=None):
            self.given = clearance
            return 0

    cells, wall = (lambda xy: np.zeros(len(xy))), (lambda xy: np.ones(len(xy)))  # noqa: E731
    decision = Decision("explore", np.zeros(2), np.ones(2), np.zeros((2, 2)), 0.5, cells, None, None, wall)
    rows = np.zeros((4, len(COL)))
    plain, walled = Keeps(), Keeps()
    walled.berth_to_boundary = True
    plain.steer(rows, decision), walled.steer(rows, decision)
    assert plain.given is cells and walled.given is wall
    mpc = load_controller("mpc")
    assert not mpc.berth_to_boundary
    assert MPCController(mpc.model, mpc.search.model_copy(update={"berth_to_boundary": True})).berth_to_boundary
