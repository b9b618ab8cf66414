import copy
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from jellymission.geometry import World
from jellymission.planning import NavigationConfig, Navigator
from jellymission.planning.frontier import Claims, Frontier, best
from jellymission.planning.kinematic import KinematicSwimmer
from jellymission.planning.settings import FrontierConfig, TeamConfig
from jellymission.planning.team import Team

D0 = 0.1
FORK = Path(__file__).resolve().parents[1] / "missions" / "caves" / "fork.geojson"
# the fork cave's own start, then two more up its trunk (x 0.385..0.615, y 0.3..1.16), 2 d0 apart
TRUNK = [(0.5, 0.45), (0.5, 0.65), (0.5, 0.85)]


@pytest.fixture(scope="module")
def fork() -> World:
    return World.from_file(FORK)


@dataclass
class TeamRun:
    decisions: int = 0  # decisions made until every bell was home
    seen_at: int | None = None  # decision at which the whole boundary had been seen
    goals: list = field(default_factory=list)  # per decision, the goal cells of the exploring bells
    waited: set = field(default_factory=set)  # bells that waited at home while the others explored
    explored_after_waiting: set = field(default_factory=set)
    modes: list = field(default_factory=list)
    tracks: list = field(default_factory=list)


def drive(team: Team, bodies: list[KinematicSwimmer], limit: int = 2000, stop: int | None = None) -> TeamRun:
    run = TeamRun()
    active = [True] * len(bodies)
    for k in range(limit if stop is None else stop):
        decisions = team.decide([b.position for b in bodies], active)
        if run.seen_at is None and team.complete:
            run.seen_at = k
        run.goals.append([n.goal_cell for n, d in zip(team.navigators, decisions) if d is not None and d.mode == "explore"])
        run.modes.append([None if d is None else d.mode for d in decisions])
        for i, (navigator, decision) in enumerate(zip(team.navigators, decisions)):
            if navigator.waiting:
                run.waited.add(i)
            elif i in run.waited and decision is not None and decision.mode == "explore":
                run.explored_after_waiting.add(i)
            if decision is None:
                continue
            if decision.pilot is None:
                active[i] = False
                continue
            bodies[i].advance(decision.pilot)
        run.decisions = k + 1
        if not any(active):
            break
    run.tracks = [np.asarray(b.track) for b in bodies]
    return run


def team_run(world: World, n: int) -> tuple[Team, TeamRun]:
    starts = [np.array(s) for s in TRUNK[:n]]
    team = Team(world, starts)
    return team, drive(team, [KinematicSwimmer(world, s) for s in starts])


@pytest.fixture(scope="module")
def fork_runs(fork):
    return {n: team_run(fork, n) for n in (1, 2, 3)}


def test_trunk_starts_are_inside_and_apart(fork):
    for s in TRUNK:
        fork.check_position(np.array(s), "start")  # raises when outside the cave
        assert fork.wall_distance(np.array(s)) > D0
    xy = np.array(TRUNK)
    gaps = np.sqrt(np.sum((xy[:, None] - xy[None]) ** 2, axis=2))[np.triu_indices(3, 1)]
    assert gaps.min() >= 1.5 * D0
    assert np.allclose(TRUNK[0], fork.start)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_team_explores_the_fork_and_comes_home(fork_runs, n):
    team, run = fork_runs[n]
    assert run.seen_at is not None and team.complete and team.coverage == pytest.approx(1.0)
    assert all(modes == "arrived" or modes is None for modes in run.modes[-1])
    assert all(n_.mode == "arrived" for n_ in team.navigators)
    assert not any(n_.exhausted for n_ in team.navigators)
    for navigator, track in zip(team.navigators, run.tracks):
        assert np.hypot(*(track[-1] - navigator.start)) <= D0


@pytest.mark.parametrize("n", [2, 3])
def test_no_two_bells_chase_the_same_goal(fork_runs, n):
    _, run = fork_runs[n]
    assert sum(len(g) > 1 for g in run.goals) > 50  # the bells did explore side by side
    for goals in run.goals:
        assert len(goals) == len(set(goals))


def test_three_bells_see_the_fork_much_sooner_than_one(fork_runs):
    # measured (kinematic, these starts): all seen at decision 486 alone, 292 with 2 bells, 256 with 3
    alone, pair, three = (fork_runs[n][1].seen_at for n in (1, 2, 3))
    assert three < 0.65 * alone and pair < 0.75 * alone
    assert fork_runs[3][1].decisions < 0.75 * fork_runs[1][1].decisions


def test_a_bell_with_every_frontier_claimed_waits_and_explores_again(fork_runs):
    team, run = fork_runs[2]
    # both start in the trunk, whose one open end only one of them can chase; the other waits at home
    # (not exhausted) until the fork offers a second frontier
    assert run.waited and run.explored_after_waiting
    assert not any(n.exhausted for n in team.navigators)


def test_team_of_one_is_a_lone_navigator(fork, fork_runs):
    _, run = fork_runs[1]
    navigator = Navigator(fork, np.array(TRUNK[0]))
    body = KinematicSwimmer(fork, navigator.start)
    decision = navigator.decide(body.position)
    while decision.pilot is not None:
        body.advance(decision.pilot)
        decision = navigator.decide(body.position)
    assert np.array_equal(np.asarray(body.track), run.tracks[0])


def test_team_restored_from_its_state_decides_as_an_unbroken_run(fork):
    starts = [np.array(s) for s in TRUNK]
    team = Team(fork, starts)
    bodies = [KinematicSwimmer(fork, s) for s in starts]
    drive(team, bodies, stop=130)  # mid-way: bells exploring and waiting
    state = {k: v.copy() for k, v in team.state().items()}
    assert sorted({k.split(".")[0] for k in state}) == ["bell0", "bell1", "bell2"]
    twins = copy.deepcopy(bodies)
    unbroken = drive(team, bodies, stop=120)
    resumed_team = Team(fork, starts)
    resumed_team.restore(state)
    resumed = drive(resumed_team, twins, stop=120)
    assert resumed.goals == unbroken.goals and resumed.modes == unbroken.modes
    for a, b in zip(resumed.tracks, unbroken.tracks):
        assert np.array_equal(a, b)


def test_team_state_of_another_size_is_refused(fork):
    state = Team(fork, [np.array(s) for s in TRUNK]).state()
    with pytest.raises(ValueError, match="bell2"):
        Team(fork, [np.array(s) for s in TRUNK[:2]]).restore(state)


def test_a_team_with_targets_goes_to_them():
    world = World(domain=(0.0, 0.0, 2.0, 2.0))
    starts = [np.array([0.3, 0.3]), np.array([0.3, 1.7])]
    targets = [np.array([1.7, 1.7]), np.array([1.7, 0.3])]  # crossing paths
    team = Team(world, starts, targets)
    bodies = [KinematicSwimmer(world, s) for s in starts]
    run = drive(team, bodies, limit=400)
    assert run.decisions < 400 and all(n.mode == "arrived" for n in team.navigators)
    for body, target in zip(bodies, targets):
        assert np.hypot(*(body.position - target)) <= D0


def test_maps_are_pooled_only_within_the_communication_range(fork):
    starts = [np.array(TRUNK[0]), np.array([2.2, 2.5])]  # the trunk and the far end of the long branch
    assert np.hypot(*(starts[1] - starts[0])) > 2.5
    apart = Team(fork, starts, team=TeamConfig(communication_range=1.0))
    apart.decide(starts, [True, True])
    first, second = apart.navigators
    assert list(apart.groups(starts)) == [0, 1]
    assert not np.array_equal(first.seen.seen, second.seen.seen)
    assert not np.array_equal(first.maze.observed, second.maze.observed)
    assert apart.coverage > max(first.seen.coverage, second.seen.coverage)
    assert np.array_equal(apart.seen_union(), first.seen.seen | second.seen.seen)

    joined = Team(fork, starts, team=TeamConfig(communication_range=3.0))
    joined.decide(starts, [True, True])
    first, second = joined.navigators
    assert list(joined.groups(starts)) == [0, 0]
    assert np.array_equal(first.seen.seen, second.seen.seen)
    assert np.array_equal(first.maze.blocked, second.maze.blocked)
    assert np.array_equal(first.maze.observed, second.maze.observed)
    assert np.array_equal(first.maze.clearance(), second.maze.clearance())
    assert joined.coverage == pytest.approx(apart.coverage)


def test_groups_link_through_a_bell_between():
    world = World(domain=(0.0, 0.0, 3.0, 3.0))
    team = Team(world, [np.array([0.5, 0.5]), np.array([1.5, 0.5]), np.array([2.5, 0.5])],
                team=TeamConfig(communication_range=1.1))
    assert list(team.groups([np.array([0.5, 0.5]), np.array([1.5, 0.5]), np.array([2.5, 0.5])])) == [0, 0, 0]
    assert list(team.groups([np.array([0.5, 0.5]), np.array([1.5, 0.5]), np.array([2.9, 2.9])])) == [0, 0, 2]


def test_other_bells_are_obstacles_for_the_clearance_not_walls(fork):
    starts = [np.array(TRUNK[0]), np.array(TRUNK[1])]
    team = Team(fork, starts)
    decisions = team.decide(starts, [True, True])
    navigator = team.navigators[0]
    probes = np.array([[0.5, 0.6], [0.5, 0.5], [0.45, 0.65], [0.5, 0.3]])
    gap = np.maximum(np.hypot(*(probes - starts[1]).T) - D0, 0.0)
    expected = np.minimum(navigator.clearance_at(probes), gap)
    assert np.array_equal(decisions[0].clearance(probes), expected)
    assert decisions[0].clearance(probes)[2] == 0.0  # within a bell diameter of the other bell
    # the maze knows nothing of the other bell
    assert not navigator.maze.blocked[navigator.maze.index(starts[1])]
    # the clearance takes the controller's batched shapes too
    assert decisions[1].clearance(probes[None]).shape == (1, 4)


def test_the_room_is_the_seen_walls_own_distance_and_other_bells_keep_off_it_too(fork):
    """Decision.room: the distance to the nearest seen boundary marker near the bell (markers d0/20 apart, so
    within 0.03 d0 of the wall's own distance), where the cells' clearance is off it by up to half a d0; the
    clearance where no marker is near; for a team, no more than the gap to another bell."""
    import shapely

    starts = [np.array(TRUNK[0]), np.array(TRUNK[1])]
    team = Team(fork, starts)
    decisions = team.decide(starts, [True, True])
    navigator = team.navigators[0]
    probes = np.array([[0.5, 0.4], [0.45, 0.45], [0.55, 0.5], [0.47, 0.35]])
    wall = np.array([min(line.distance(shapely.Point(p)) for line in fork.boundary_lines) for p in probes])
    alone = navigator.room_at(decisions[0].nearest)
    assert np.all(np.abs(alone(probes) - wall) < 0.03 * D0)
    assert np.max(np.abs(navigator.clearance_at(probes) - wall)) > 0.1 * D0  # the cells are coarser
    gap = np.maximum(np.hypot(*(probes - starts[1]).T) - D0, 0.0)
    assert np.array_equal(decisions[0].room(probes), np.minimum(alone(probes), gap))
    assert decisions[0].room(probes[None]).shape == (1, 4)  # the controllers' batched shapes
    nowhere = navigator.room_at(lambda xy: np.full(np.shape(xy), np.nan))
    assert np.array_equal(nowhere(probes), navigator.clearance_at(probes))


def test_inactive_bells_sense_but_do_not_plan(fork):
    starts = [np.array(TRUNK[0]), np.array([2.2, 2.5])]
    team = Team(fork, starts, team=TeamConfig(communication_range=1.0))
    decisions = team.decide(starts, [True, False])
    assert decisions[1] is None and team.navigators[1].seen.seen.any()


def frontier(cells, goal, cost):
    return Frontier(np.array(cells), goal, cost)


def test_claimed_clusters_are_not_eligible_and_nearby_gain_is_discounted():
    centres = np.array([[x * 0.05, 0.0] for x in range(40)])
    config = FrontierConfig(gain_weight=1.0)
    near = frontier(range(0, 6), 2, 4.0)  # cost - gain: -2
    far = frontier(range(20, 23), 21, 0.5)  # 0.5 - 3 = -2.5
    assert best([near, far], config) is far
    assert best([near, far], config, Claims((), 0.4), centres) is far
    # the cluster holding a claimed goal is out, whatever it is worth
    assert best([near, far], config, Claims((21,), 0.4), centres) is near
    assert best([far], config, Claims((22,), 0.4), centres) is None
    # a claim 0.1 from far's goal (P = 0.75): far is worth 0.5 - 3 * 0.25 = -0.25, near (1.0 away) -2
    assert best([near, far], config, Claims((23,), 0.4), centres) is near
    # with no discount radius the claim near far does not matter
    assert best([near, far], config, Claims((23,), 0.0), centres) is far


def test_team_config_defaults_and_bounds():
    config = TeamConfig()
    assert config.communication_range is None and config.finish == "all" and config.discount_radius is None
    team = Team(World(domain=(0.0, 0.0, 1.0, 1.0)), [np.array([0.5, 0.5])])
    assert team.discount_radius == NavigationConfig().sensing.radius == 4 * D0
    with pytest.raises(ValueError):
        TeamConfig(communication_range=0.0)
    with pytest.raises(ValueError):
        TeamConfig(finish="some")
    with pytest.raises(ValueError, match="1 to 8"):
        Team(World(domain=(0.0, 0.0, 1.0, 1.0)), [np.array([0.5, 0.5])] * 9)
