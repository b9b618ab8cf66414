"""The route state (controllers/route.py), the period map's world (learning/model_world.py) and model-based
SAC in it (learning/dyna.py), on the shipped map and the campaign sample."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from jellymission.cli import main
from jellymission.controllers import SHIPPED_DIR
from jellymission.controllers import load as load_controller
from jellymission.controllers.period_map import history, load, periods
from jellymission.controllers.polyline import Polyline
from jellymission.controllers.route import AHEAD, RoutePolicy, mirror_route_states, route_states, rule, state_size
from jellymission.learning.dataset import load as load_dataset
from jellymission.learning.distil import DistilConfig, distil, teach
from jellymission.learning.model_world import Course, ModelWorld, Rewards
from jellymission.scales import D0
from jellymission.swimmer.actions import MIRROR, Action
from jellymission.swimmer.state import COL

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = Path(__file__).parent / "data" / "campaign_sample.h5"
SUITE = ROOT / "missions" / "suites" / "navigation.yaml"
REST = history(np.zeros((0, 4)), 0, 3)  # three periods at rest under A3, as a mission starts


@pytest.fixture(scope="module")
def model():
    return load(SHIPPED_DIR / "mpc.pt")[0]


def straight(length=1.0, wall_y=None):
    """A course along +x from the origin; with wall_y, a wall along y = wall_y (and nothing else)."""
    def clearance(xy):
        return np.full(len(xy), np.inf) if wall_y is None else np.abs(np.asarray(xy)[:, 1] - wall_y)
    return Course("straight", Polyline(np.array([[0.0, 0.0], [length, 0.0]])), clearance, np.zeros(2), 0.0)


def test_route_state_reads_the_route_in_the_bells_frame():
    course = straight()
    motion, past = REST
    one = lambda centre, psi: route_states(motion[None], past[None], np.array([psi]), np.array([centre], float),
                                           course.route.project(np.array([centre], float))[0], course.route, None)[0]
    s = one([0.0, 0.1], 0.0)  # one d0 left of the route, along it
    assert len(s) == state_size(3) == 41
    points = s[21:33].reshape(-1, 2)
    assert np.allclose(points[:, 0], AHEAD / D0) and np.allclose(points[:, 1], -1.0)
    assert s[33] == pytest.approx(8.0) and np.allclose(s[34:], 3.0)  # length left and clearances at their caps
    assert rule(s, 3)[0] == Action.RIGHT  # 14 degrees off at 4 d0: the rule turns to the route
    assert rule(one([0.0, 0.02], 0.0), 3)[0] == Action.FORWARD
    across = one([0.0, 0.0], np.pi / 2)  # pointing across the route: its points lie to the right
    assert np.all(across[21:33].reshape(-1, 2)[:, 1] < 0) and rule(across, 3)[0] == Action.RIGHT


def test_the_mirror_of_a_route_state_is_the_state_of_the_mirror_image_bell():
    """A bell beside a straight route between walls at y = +-0.15, and its reflection across the route: the
    reflected bell's state is mirror_route_states of the first's, and the rule's stroke swaps sides."""
    route = Polyline(np.array([[0.0, 0.0], [1.0, 0.3], [1.5, 0.3]]))
    mirrored = Polyline(route.points * [1.0, -1.0])
    clearance = lambda xy: 0.15 - np.abs(np.asarray(xy)[:, 1]) + 0.1 * np.asarray(xy)[:, 0]  # noqa: E731
    flipped = lambda xy: clearance(np.asarray(xy) * [1.0, -1.0])  # noqa: E731
    motion = np.array([[[0.05, 0.03, 0.004], [0.07, 0.035, -0.002], [0.02, 0.04, 0.001]]])
    past = np.array([[1, 2, 0]])
    centre, psi = np.array([[0.3, 0.12]]), np.array([0.4])
    s = route_states(motion, past, psi, centre, route.project(centre)[0], route, clearance)
    m = route_states(motion * [-1.0, 1.0, -1.0], MIRROR[past], -psi, centre * [1.0, -1.0],
                     mirrored.project(centre * [1.0, -1.0])[0], mirrored, flipped)
    assert np.allclose(mirror_route_states(s, 3), m) and not np.allclose(s, m)
    assert np.allclose(mirror_route_states(m, 3), s)
    assert rule(m, 3)[0] == MIRROR[rule(s, 3)[0]]


def test_the_teacher_labels_bells_on_their_courses_where_they_are(model):
    """mpc as the model world's teacher: a bell on a straight course swimming along it is told A0; one on a
    course 1 d0 ahead of its start, pointing 60 degrees left of the route, is told to turn right."""
    mpc = load_controller("mpc")
    world = ModelWorld(model, [straight(2.0)])
    rng = np.random.default_rng(1)
    cruise = np.tile([0.0, 0.04, 0.0], (3, 1))
    w = world.place(rng, np.repeat(cruise[None], 2, 0), np.zeros((2, 3), int), at_start=1.0)
    w["centre"] = np.array([[0.5, 0.0], [0.5, 0.0]])
    w["along"] = np.array([0.5, 0.5])
    w["psi"] = np.array([0.0, np.radians(60)])
    assert teach(world, mpc, w).tolist() == [Action.FORWARD, Action.RIGHT]


def test_a_bell_that_missed_the_target_reads_the_line_back_and_is_turned_back(model):
    """A bell past a course's end, out of reach of the target, reads its route state on the line a
    mission's planner gives it, the straight line back to the target; mpc, the teacher, turns a bell
    swimming away from the target towards it."""
    mpc = load_controller("mpc")
    world = ModelWorld(model, [straight(1.0)])
    w = world.place(np.random.default_rng(3), np.tile([0.0, 0.04, 0.0], (2, 3, 1)), np.zeros((2, 3), int),
                    at_start=1.0)
    # past the end and to its right, swimming on along +x: the target lies 130 degrees to the left
    w["centre"], w["psi"], w["along"] = np.array([[1.1, -0.12], [0.5, 0.0]]), np.zeros(2), np.array([1.0, 0.5])
    s = world.states(w)
    back = Polyline(np.array([w["centre"][0], [1.0, 0.0]]))
    alone = route_states(w["motion"][:1], w["past"][:1], w["psi"][:1], w["centre"][:1], np.zeros(1), back, None)
    assert np.allclose(s[0], alone[0])
    points = s[0, 21:33].reshape(-1, 2)
    assert np.all(points[:, 0] < 0) and np.all(points[:, 1] > 0)  # behind, to the left
    on_course = route_states(w["motion"][1:], w["past"][1:], w["psi"][1:], w["centre"][1:], w["along"][1:],
                             world.courses[0].route, None)
    assert np.allclose(s[1], on_course[0])  # a bell short of the end reads the course itself
    assert teach(world, mpc, w)[0] == Action.LEFT


def test_distilling_counts_arrival_within_the_reach_sac_is_given(model):
    """The distilling's world and its teacher take the recipe's rewards: with the default reach (1 d0) mpc
    arrives at the end of a straight course it starts 30 degrees off; with a reach of 1e-5 d0 the same bell,
    which turns onto the route and passes the end a little to one side, has not arrived."""
    mpc = load_controller("mpc")
    episodes = [e.rows for e in load_dataset(SAMPLE).episodes]
    config = DistilConfig(teacher="mpc", rounds=1, courses=1, bells=2, periods=2, epochs=1, hidden=8,
                          eval_periods=20)
    course = straight(0.5)
    course.heading = np.radians(30)
    loose = distil(model, mpc, [course], episodes, config)
    tight = distil(model, mpc, [course], episodes, config, Rewards(reach=1e-6))
    assert loose["in_map"]["teacher"]["arrived"] == 1.0
    assert tight["in_map"]["teacher"]["arrived"] == 0.0


def test_a_period_moves_the_bell_rewards_progress_and_ends_at_arrival_or_contact(model):
    world = ModelWorld(model, [straight(0.3), straight(1.0, wall_y=-0.15)], Rewards(time=0.2))
    rng = np.random.default_rng(0)
    w = world.place(rng, np.repeat(REST[0][None], 3, 0), np.repeat(REST[1][None], 3, 0), at_start=1.0)
    w["course"] = np.array([0, 1, 1])
    w["centre"] = np.array([[0.25, 0.0], [0.2, 0.0], [0.2, 0.0]])
    w["psi"] = np.array([0.0, 0.0, -np.pi / 2])
    w["along"] = np.array([0.25, 0.2, 0.2])
    forward = np.array([[0.0, 0.04, 0.0]] * 2 + [[0.0, 0.1, 0.0]])  # real periods: 0.4 and 1 d0 along the axis
    nxt, r, done, spread, why = world.step(w, np.zeros(3, int), rng, outcome=forward)
    assert np.allclose(nxt["centre"], [[0.29, 0.0], [0.24, 0.0], [0.2, -0.1]])
    assert list(why) == [1, 0, 2] and list(done) == [True, False, True]  # arrived, on, touched the wall
    assert r[1] == pytest.approx(0.4 - 0.2) and r[0] == pytest.approx(0.5 - 0.2)  # arrival: the rest of the route
    assert r[2] < -20  # the contact's price
    # the map's own period from rest under A0: forward along the axis, the members nearly agreeing
    nxt, r, done, spread, why = world.step(w, np.zeros(3, int), rng)
    travel = nxt["centre"] - w["centre"]
    assert travel[1, 0] > 0.01 and abs(travel[1, 1]) < 0.3 * travel[1, 0] and np.all(spread < 0.2)


def test_route_policy_trains_the_same_from_the_same_seed_and_runs_as_a_controller(tmp_path, capsys):
    out = tmp_path / "route.pt"
    args = ["train", str(SAMPLE), "--state", "route", "--suite", str(SUITE), "--families", "open_water", "passage",
            "--dyna.simulated", "3000", "--dyna.bells", "256", "--dyna.courses-per-family", "1", "--dyna.rollout", "4",
            "--dyna.eval-every", "2", "--sac.hidden", "16", "--no-progress"]
    assert main([*args, "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    card = json.loads(out.with_suffix(".json").read_text())
    assert printed["state"] == card["state"] == "route" and card["simulated_periods"] >= 3000
    # the real decisions behind it: the map's three campaigns and the sample
    assert card["real_decisions"] == sum(d["decisions"] for d in card["map"]["datasets"]) + card["datasets"][0]["decisions"]
    assert card["courses"] == ["open_water-30000", "passage-30000"]
    assert (tmp_path / "route.curves.png").stat().st_size > 0
    again = tmp_path / "again.pt"
    assert main([*args, "--out", str(again)]) == 0
    a, b = (torch.load(p, weights_only=True)["state_dict"] for p in (out, again))
    assert all(torch.equal(a[k], b[k]) for k in a)

    controller = load_controller(str(out))
    assert isinstance(controller, RoutePolicy) and controller.follows_path and controller.prior == 0.1
    rows = [e.rows for e in load_dataset(SAMPLE).episodes][1]
    path = np.array([rows[0, [COL["centre_x"], COL["centre_y"]]], [1.2, 1.2]])
    for k in range(4, len(rows) - 1):
        action = controller.act(rows[: k + 1], path[-1], path, None)
        quarter = int(rows[k, COL["quarter"]] + 1) % 4
        assert action in range(4)
        if quarter:
            assert action == rows[k + 1 - quarter, COL["action"]]


def test_a_route_policy_on_top_of_mpc_distilled_carries_its_prior(tmp_path, capsys):
    """--distil.teacher mpc: the student's rounds are on the card, the file holds the student, and the
    policy's prior strokes are the student's greedy ones."""
    out = tmp_path / "route-mpc.pt"
    args = ["train", str(SAMPLE), "--state", "route", "--suite", str(SUITE), "--families", "open_water",
            "--distil.teacher", "mpc", "--distil.rounds", "2", "--distil.courses", "1", "--distil.bells", "6",
            "--distil.periods", "4", "--distil.epochs", "2", "--distil.hidden", "8", "--distil.eval-periods", "3",
            "--dyna.simulated", "600", "--dyna.bells", "64", "--dyna.courses-per-family", "1", "--dyna.rollout", "2",
            "--dyna.eval-every", "2", "--sac.hidden", "16", "--no-progress", "--out", str(out)]
    assert main(args) == 0
    card = json.loads(out.with_suffix(".json").read_text())
    assert [r["round"] for r in card["distil"]["rounds"]] == [0, 1]
    assert card["distil"]["labels"] == 2 * sum(r["new_labels"] for r in card["distil"]["rounds"])  # with mirrors
    assert set(card["distil"]["in_map"]) == {"student", "teacher", "rule"}
    policy = load_controller(str(out))
    assert isinstance(policy, RoutePolicy) and policy.prior_policy is not None
    states = np.random.default_rng(0).normal(size=(20, state_size(3)))
    assert np.array_equal(policy.prior_strokes(states), policy.prior_policy.strokes(states))


def test_route_recipe_needs_a_suite(tmp_path, capsys):
    assert main(["train", str(SAMPLE), "--state", "route", "--out", str(tmp_path / "x.pt"), "--no-progress"]) == 2
    assert capsys.readouterr().err.strip().startswith("error: suite:")
    assert not (tmp_path / "x.pt").exists()


def test_finetune_collects_fluid_episodes_appends_them_and_resumes(tmp_path, capsys):
    from jellymission.learning.finetune import read_episodes

    base = tmp_path / "base.pt"
    assert main(["train", str(SAMPLE), "--state", "route", "--suite", str(SUITE), "--families", "single_obstacle",
                 "--dyna.simulated", "2000", "--dyna.bells", "256", "--dyna.courses-per-family", "1",
                 "--dyna.rollout", "4", "--sac.hidden", "16", "--out", str(base), "--no-progress"]) == 0
    out = tmp_path / "tuned.pt"
    args = ["finetune", str(base), "--suite", str(SUITE), "--families", "single_obstacle", "--finetune.periods", "3",
            "--finetune.episodes", "1", "--finetune.updates", "1", "--out", str(out), "--no-progress"]
    capsys.readouterr()
    assert main([*args, "--decisions", "10"]) == 0
    first = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    episodes = read_episodes(out.with_suffix(".fluid.h5"))
    assert first["fluid_episodes"] == len(episodes) == 1 and episodes[0]["name"] == "single_obstacle-40000"
    assert episodes[0]["decisions"] == first["fluid_decisions"] == 12  # three periods
    assert len(episodes[0]["s"]) == 2 and episodes[0]["s"].shape[1] == state_size(3)  # 3 choices, the last cut
    card = json.loads(out.with_suffix(".json").read_text())
    assert card["real_decisions"] == json.loads(base.with_suffix(".json").read_text())["real_decisions"] + 12
    assert isinstance(load_controller(str(out)), RoutePolicy)
    assert main([*args, "--decisions", "10"]) == 2  # an earlier fine-tuning in the way
    assert "--resume" in capsys.readouterr().err
    assert main([*args, "--decisions", "20", "--resume"]) == 0
    assert [e["name"] for e in read_episodes(out.with_suffix(".fluid.h5"))] == ["single_obstacle-40000",
                                                                                "single_obstacle-40001"]


@pytest.mark.parametrize("name", ["route", "route-mpc-near"])
def test_route_recipes_are_what_made_the_shipped_route_policies(name):
    """The recipe files resolve to the settings the shipped route policies' cards recorded when they were
    trained, and each file's real decisions are the campaigns' and the map's."""
    from jellymission.learning import recipe

    r = recipe.load(ROOT / "missions" / "recipes" / f"{name}.yaml", "route")
    card = json.loads((SHIPPED_DIR / f"{name}.json").read_text())
    for section in ("dyna", "rewards", "sac"):
        cls = type(r.sections[section])
        assert r.sections[section] == cls.from_record(card[section]), section
    if card.get("distil") is not None:
        assert r.sections["distil"] == type(r.sections["distil"]).from_record(card["distil"]["config"])
    assert [p.name for p in r.datasets] == [d["file"] for d in card["datasets"]] and all(p.exists() for p in r.datasets)
    assert card["real_decisions"] == 16759
    policy = load_controller(name)
    assert isinstance(policy, RoutePolicy) and (policy.prior_policy is not None) == (card.get("distil") is not None)


def test_a_route_policy_with_the_search_on_top_takes_a_plan_only_where_it_beats_the_networks_own(tmp_path):
    """A file made by with_rollout: mpc's search with the network in the plans' tails. Where no plan may beat
    the network's own (an infinite margin) it swims the network's strokes; with the shipped margin it takes
    another first stroke only where that plan's rollout costs less, and on the campaign sample's decisions it
    does somewhere, so the search is what picks the stroke. With `within`, only on a trip's last stretch."""
    from jellymission.controllers.route import load_route_policy, with_rollout
    from jellymission.files import read_torch, write_torch
    from jellymission.planning.navigator import Decision
    from jellymission.swimmer.state import axis_angle

    base, search = read_torch(SHIPPED_DIR / "route-mpc-near.pt"), read_torch(SHIPPED_DIR / "mpc.pt")
    policy = load_route_policy(write_torch(tmp_path / "rollout.pt", with_rollout(base, search)))
    near = load_route_policy(write_torch(tmp_path / "near.pt", with_rollout(base, search, 3 * D0)))
    plain = load_controller("route-mpc-near")
    planner = policy.planner
    assert planner.base is policy and "rollout" in json.loads(policy.meta["card"]["card"])
    plans = np.vstack([np.full((1, planner.search.free), -1), planner.plans])  # row 0: the network's own plan
    greedy = planner.search.model_copy(update={"margin": 1e9})
    rows = load_dataset(SAMPLE).episodes[0].rows
    rng = np.random.default_rng(0)
    differ = 0
    for k in np.flatnonzero(rows[:, COL["quarter"]] == 3)[2:] + 1:  # the period choices
        here = rows[k - 1, [COL["centre_x"], COL["centre_y"]]]
        bearing = rng.uniform(-np.pi, np.pi)
        goal = here + 4 * D0 * np.array([np.cos(bearing), np.sin(bearing)])
        line = np.array([here, goal])
        to = Decision("target", goal, goal, line, 0.0)
        own, stroke = plain.steer(rows[:k], to), policy.steer(rows[:k], to)
        if stroke != own:
            differ += 1
            table = periods(rows[:k])
            motion, past = history(table, len(table), planner.model.config.history)
            cost, first = planner.rollout(motion[None], past[None], axis_angle(rows[k - 1:k]), here[None], goal[None],
                                          plans, line)
            assert first[0, 0] == own and cost[0].min() < cost[0, 0]
        assert policy.steer(rows[:k], Decision("explore", goal, goal, line, 0.0)) == stroke
        assert near.steer(rows[:k], to) == own  # 4 d0 to go: the network
        close = here + (goal - here) / 2
        assert near.steer(rows[:k], Decision("home", close, close, np.array([here, close]), 0.0)) == \
            policy.steer(rows[:k], Decision("home", close, close, np.array([here, close]), 0.0))
        planner.search, shipped = greedy, planner.search
        assert policy.steer(rows[:k], to) == own
        planner.search = shipped
    assert differ > 0
