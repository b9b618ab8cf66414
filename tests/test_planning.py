import numpy as np
import pytest
import shapely

from jellymission.geometry import World, circle, random_obstacles
from jellymission.planning import CostConfig, Maze, MazeConfig, Navigator, penalty
from jellymission.planning.astar import astar
from jellymission.planning.frontier import frontier_cells
from jellymission.planning.kinematic import KinematicSwimmer
from jellymission.planning.pilot import line_of_sight, pilot, taut
from jellymission.planning.trip import kinematic_trip

D0 = 0.1
FIELD = (0.0, 0.0, 3.2, 3.2)
START, TARGET = (0.3, 0.3), (2.9, 2.9)


def blank(n=16):
    return Maze((0.0, 0.0, n * 0.05, n * 0.05), MazeConfig(cell=0.05))


def cell(maze, row, col):
    return row * maze.nx + col


def test_astar_goes_through_the_gap_and_never_enters_blocked_cells():
    maze = blank()
    wall_cells = [cell(maze, r, 8) for r in range(16) if r != 12]
    maze.blocked[wall_cells] = True
    passable = maze.passable(unknown_free=True)
    path = astar(maze, cell(maze, 2, 2), cell(maze, 2, 14), passable, penalty(maze, CostConfig()))
    assert path is not None and cell(maze, 12, 8) in path
    assert not maze.blocked[path].any()


def test_astar_does_not_squeeze_between_diagonal_blocked_cells():
    maze = blank()
    # A staircase wall: every step is only diagonally connected, so the wall has diagonal gaps.
    maze.blocked[[cell(maze, r, r) for r in range(16)]] = True
    passable = maze.passable(unknown_free=True)
    assert astar(maze, cell(maze, 12, 2), cell(maze, 2, 12), passable, penalty(maze, CostConfig())) is None


def test_pilot_is_the_target_when_close_and_visible_else_on_the_path_near_r():
    maze = blank(32)
    passable = maze.passable(unknown_free=True)
    eye = np.array([0.125, 0.125])
    path = maze.centres[[cell(maze, 2, c) for c in range(2, 30)]]
    no_walls = np.zeros((0, 2, 2))
    near_target = np.array([0.3, 0.2])
    assert np.array_equal(pilot(maze, passable, eye, path, 0.4, no_walls, near_target), near_target)
    aim = pilot(maze, passable, eye, path, 0.4, no_walls, path[-1])
    assert np.hypot(*(aim - eye)) == pytest.approx(0.4, abs=0.05)
    # A seen wall between the swimmer and the target: the pilot stays on the swimmer's side.
    walls = np.array([[[0.2, 0.0], [0.2, 0.4]]])
    aim = pilot(maze, passable, eye, path, 0.4, walls, near_target)
    assert aim[0] < 0.2


def test_frontier_is_observed_free_space_next_to_unknown():
    maze = blank()
    maze.observed[[cell(maze, r, c) for r in range(4, 8) for c in range(4, 8)]] = True
    maze.blocked[[cell(maze, 4, c) for c in range(4, 8)]] = True
    front = frontier_cells(maze).reshape(maze.ny, maze.nx)
    assert front[5:8, 4].all() and front[7, 4:8].all() and not front[6, 6] and not front[4].any()


def test_a_pocket_of_unknown_water_with_no_unseen_boundary_is_no_frontier():
    """A dead end whose walls are all seen (blocked) but whose last cells are not yet observed: its edge is a
    frontier by cells alone, none once the unseen boundary points are given (there are none in the pocket),
    and a frontier again when an unseen point lies in it (a pillar in the dark)."""
    maze = blank()
    # a corridor along x, rows 5-7, walls in rows 4 and 8 and an end wall in column 12; observed to column 9
    maze.blocked[[cell(maze, r, c) for r in (4, 8) for c in range(2, 13)]] = True
    maze.blocked[[cell(maze, r, 12) for r in range(4, 9)]] = True
    maze.blocked[[cell(maze, r, 2) for r in range(4, 9)]] = True
    maze.observed[[cell(maze, r, c) for r in range(5, 8) for c in range(3, 10)]] = True
    by_cells = frontier_cells(maze).reshape(maze.ny, maze.nx)
    assert by_cells[5:8, 9].all() and by_cells.sum() == 3
    assert not frontier_cells(maze, np.zeros((0, 2))).any()
    pillar = maze.centres[[cell(maze, 6, 11)]]
    assert np.array_equal(frontier_cells(maze, pillar), by_cells.ravel())
    elsewhere = maze.centres[[cell(maze, 14, 14)]]  # outside the sealed corridor: no way there from it
    assert not frontier_cells(maze, elsewhere).any()


@pytest.mark.parametrize("seed", range(6))
def test_random_field_reaches_target_without_entering_blocked_cells(seed):
    obstacles = random_obstacles(seed, FIELD, 25, keep_clear=[START, TARGET], min_gap=0.1)
    world = World(domain=FIELD, obstacles=obstacles, start=START, target=TARGET)
    navigator = Navigator(world, START, TARGET)
    body = KinematicSwimmer(world, START, heading=0.0)
    decision = navigator.decide(body.position)
    for _ in range(2000):
        if decision.pilot is None:
            break
        cells = navigator.maze.index(decision.path[1:-1])
        assert not navigator.maze.blocked[cells].any()
        body.advance(decision.pilot)
        decision = navigator.decide(body.position)
    assert decision.mode == "arrived"
    assert np.hypot(*(body.position - TARGET)) <= D0
    assert body.crossings == 0
    boundary = shapely.MultiLineString(list(world.boundary_lines))
    assert not shapely.LineString(body.track).intersects(boundary)


def test_enclosed_target_is_reported_unreachable():
    # A ring of rock around the target: the swimmer goes round it until the seen ring closes.
    ring = circle((1.6, 1.6), 0.5).difference(circle((1.6, 1.6), 0.3))
    world = World(domain=FIELD, obstacles=[ring])
    result = kinematic_trip(world, START, (1.6, 1.6), heading=0.0, max_periods=300)
    assert result.mode == "unreachable" and not result.reached
    assert result.t_over_T < 300


def test_pilot_keeps_to_one_side_of_an_obstacle_dead_ahead():
    # The evaluation's layout 1016: a cylinder straight between start and target. A swimmer that wobbles
    # a little sideways as it swims up used to get a pilot on the left at one decision and on the right
    # at the next (A* ties the two sides), and it turned to each in turn straight into the cylinder.
    centre, radius = np.array([0.8, 0.72]), 0.12
    world = World(domain=(0.0, 0.0, 1.6, 1.6), obstacles=[circle(tuple(centre), radius)])
    navigator = Navigator(world, (0.8, 0.25), (0.8, 1.25))
    sides = []
    for k, y in enumerate(np.arange(0.25, 0.52, 0.01)):
        position = np.array([0.8 + 0.015 * np.sin(1.3 * k), y])
        aim = navigator.decide(position).pilot
        sides.append(np.sign(aim[0] - centre[0]))
    changes = np.flatnonzero(np.diff(sides) != 0)
    assert len(changes) <= 1 and (len(changes) == 0 or changes[0] < 3), sides


def test_paths_round_an_obstacle_are_on_one_side_or_the_other():
    # which side matters, not the path's shape: a fresh path on the followed side replaces it at once
    world = World(domain=(0.0, 0.0, 1.6, 1.6), obstacles=[circle((0.8, 0.72), 0.12)])
    navigator = Navigator(world, (0.8, 0.25), (0.8, 1.25))
    navigator.decide(np.array([0.8, 0.45]))  # the cylinder's near half is seen from here
    assert navigator.maze.blocked.any()

    def path(*corners):
        points = np.vstack([np.linspace(a, b, 50) for a, b in zip(corners[:-1], corners[1:])])
        cells = navigator.maze.index(points)
        return [int(c) for i, c in enumerate(cells) if i == 0 or c != cells[i - 1]]

    left = path((0.8, 0.45), (0.55, 0.72), (0.8, 1.25))
    left_staircase = path((0.8, 0.45), (0.55, 0.45), (0.55, 1.0), (0.8, 1.25))
    right = path((0.8, 0.45), (1.05, 0.72), (0.8, 1.25))
    assert navigator._same_side(left, left_staircase)
    assert not navigator._same_side(left, right) and not navigator._same_side(right, left_staircase)


def test_taut_route_cuts_the_staircase_and_keeps_off_what_is_seen():
    maze = blank(32)
    no_walls = np.zeros((0, 2, 2))
    # an open maze: A*'s staircase (along x, then diagonal) pulls taut to one straight leg
    passable = maze.passable(unknown_free=True)
    stairs = maze.centres[[cell(maze, 2, c) for c in range(2, 12)] + [cell(maze, 2 + k, 12 + k) for k in range(1, 15)]]
    route = taut(maze, passable, stairs, no_walls)
    assert np.array_equal(route, stairs[[0, -1]])
    # a block in the way: the route bends at the path's corner, and each leg is in sight and clear
    maze.blocked[[cell(maze, r, c) for r in range(3, 8) for c in range(11, 13)]] = True
    maze._clearance = None
    passable = maze.passable(unknown_free=True)
    path = maze.centres[astar(maze, cell(maze, 5, 2), cell(maze, 5, 28), passable, penalty(maze, CostConfig()))]
    route = taut(maze, passable, path, no_walls, clearance=0.05)
    assert 2 < len(route) < len(path) and np.array_equal(route[[0, -1]], path[[0, -1]])
    clear = passable & (maze.clearance() >= 0.05)
    for a, b in zip(route[:-1], route[1:]):
        assert line_of_sight(maze, clear, a, b[None], no_walls)[0]


def test_navigator_clearance_counts_the_domain_edge():
    world = World(domain=(0.0, 0.0, 1.6, 1.6), obstacles=[circle((0.8, 0.8), 0.1)])
    navigator = Navigator(world, (0.5, 0.5), (1.3, 1.3))
    decision = navigator.decide(np.array([0.5, 0.5]))
    gaps = decision.clearance(np.array([[0.05, 0.8], [0.8, 0.6], [0.3, 0.3]]))
    assert gaps[0] == pytest.approx(0.05)  # the box edge, nearer than anything seen
    assert gaps[1] < 0.16  # the obstacle's blocked cells (0.1 from the point, to a cell), seen from the start
    assert gaps[2] == pytest.approx(0.3)
    assert np.array_equal(decision.route[0], [0.5, 0.5]) and np.array_equal(decision.route[-1], [1.3, 1.3])


def test_frontier_goal_is_on_the_corridor_centreline_and_the_explore_route_leads_past_it():
    from jellymission.planning.frontier import frontiers, path_costs
    from jellymission.planning.navigator import lead_on

    maze = blank(32)
    # a corridor along x between walls in rows 4 and 10 (centreline row 7), seen up to column 20
    maze.blocked[[cell(maze, r, c) for r in (4, 10) for c in range(32)]] = True
    maze.observed[[cell(maze, r, c) for r in range(4, 11) for c in range(21)]] = True
    maze._clearance = None
    here = cell(maze, 5, 2)  # the swimmer by one wall
    passable = maze.passable(unknown_free=False)
    costs = path_costs(maze, here, passable, np.zeros(maze.size))  # no wall penalty: geometry alone
    (nearest,) = frontiers(maze, costs, np.zeros(maze.size, bool))
    assert nearest.goal // maze.nx == 5  # without a clearance the cheapest cell: the swimmer's side
    (centred,) = frontiers(maze, costs, np.zeros(maze.size, bool), goal_clearance=0.2)
    assert centred.goal == cell(maze, 7, 20) and np.array_equal(centred.cells, nearest.cells)
    route = np.array([[0.1, 0.1], [0.4, 0.5], [0.7, 0.9]])
    led = lead_on(route, 0.5)
    assert np.array_equal(led[:3], route) and np.allclose(led[3], [1.0, 1.3])
    assert np.array_equal(lead_on(route[:1], 0.5), route[:1])


@pytest.mark.parametrize("turn_cost, ahead", [(12.0, True), (0.0, False)])
def test_a_new_frontier_goal_prices_the_turn_to_it(turn_cost, ahead):
    """Down a corridor seen from column 6 to 26, with both ends unknown, a bell at column 14 swimming +x:
    the open end behind it is the nearer (8 cells against 12), the one ahead is the one it is heading for.
    With the turn priced (a U-turn 12 cells) it keeps on; without, it turns round."""
    from jellymission.planning.settings import FrontierConfig, NavigationConfig

    world = World(domain=(0.0, 0.0, 1.6, 1.6), walls=[shapely.LineString([(0.1, 1.4), (1.5, 1.4)])])
    config = NavigationConfig(frontier=FrontierConfig(turn_cost=turn_cost, goal_clearance=0.0))
    navigator = Navigator(world, (0.725, 0.375), config=config)
    maze = navigator.maze
    maze.blocked[[cell(maze, r, c) for r in (4, 10) for c in range(3, 30)]] = True  # open round its ends, to the wall above
    maze.observed[[cell(maze, r, c) for r in range(4, 11) for c in range(6, 27)]] = True
    maze._clearance = None
    navigator.trail = np.array([[0.525, 0.375], [0.575, 0.375], [0.625, 0.375], [0.675, 0.375]])
    decision = navigator.plan(np.array([0.725, 0.375]))
    assert decision.mode == "explore"
    assert (decision.goal[0] > 1.0) == ahead and (decision.goal[0] < 0.4) == (not ahead)


def test_kinematic_point_pressed_against_a_wall_slides_along_it():
    """A pilot just beyond a wall the point already touches: the straight move would press into the wall
    and is refused; the point slides along the wall instead of standing still (it stood, for good, in
    a team's tuning cave)."""
    # the wall closes in along +x, so that a slide along x alone brings the point nearer it too
    world = World(domain=(0.0, 0.0, 1.6, 1.6), walls=[shapely.LineString([(0.1, 0.56), (1.5, 0.54)])])
    point = KinematicSwimmer(world, (0.5, 0.4), heading=0.0)
    point.position = np.array([0.5, 0.5044])  # the wall a little less than the body radius (0.05) away
    point.speed = 0.02
    start = point.position.copy()
    point.advance(np.array([1.0, 0.6]))
    assert point.position[0] - start[0] > 0.003
    assert world.wall_distance(point.position) >= world.wall_distance(start) - 1e-12
    assert not world.crosses(start, point.position)


@pytest.mark.parametrize("left_open", [False, True])
def test_a_stale_frontier_goal_is_set_aside_not_given_up(left_open):
    """A bell that cannot get nearer its frontier goal (it stands still here) drops it after `patience`
    decisions. With another frontier left (the corridor's other end) it goes there and the stale one waits;
    with none, the stale one is chased again rather than exploration ending with the rest of the cave unseen
    (a test cave's bell, slow to turn out of its start room, was sent home with 35% of it seen)."""
    from jellymission.planning.settings import FrontierConfig, NavigationConfig

    world = World(domain=(0.0, 0.0, 1.6, 1.6), walls=[shapely.LineString([(0.1, 1.4), (1.5, 1.4)])])
    config = NavigationConfig(frontier=FrontierConfig(patience=5, goal_clearance=0.0, turn_cost=0.0))
    navigator = Navigator(world, (0.725, 0.375), config=config)
    maze = navigator.maze
    maze.blocked[[cell(maze, r, c) for r in (4, 10) for c in range(3, 30)]] = True
    if not left_open:
        maze.blocked[[cell(maze, r, 5) for r in range(4, 11)]] = True  # the corridor's left end is closed
    maze.observed[[cell(maze, r, c) for r in range(4, 11) for c in range(6, 27)]] = True
    maze._clearance = None
    here = np.array([0.725, 0.375])
    first = navigator.plan(here)
    assert first.mode == "explore"
    right = first.goal[0] > 1.0
    goals = [navigator.plan(here) for _ in range(12)]
    assert all(d.mode == "explore" for d in goals) and not navigator.exhausted
    assert not navigator.excluded.any()  # nothing was given up for good
    if left_open:
        # the stale goal's end waits while the other end is chased
        assert any((d.goal[0] > 1.0) != right for d in goals) and navigator.set_aside.any()
    else:
        assert all(d.goal[0] > 1.0 for d in goals)  # the one way on, chased again (its cells 1 d0 from the goal
        assert np.array_equal(goals[-1].goal, first.goal)  # set aside first, then all of it come back)
    again = Navigator(world, (0.725, 0.375), config=config)
    again.restore(navigator.state())
    assert np.array_equal(again.set_aside, navigator.set_aside)
