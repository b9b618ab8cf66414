"""Orchestration of one decision: sense, update the maze, pick the goal (target, frontier or home), A*, pilot."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Literal

import numpy as np
import shapely

from ..geometry import World
from ..geometry.sensing import NearMarkers, SeenMap, Sensor
from ..scales import D0
from . import frontier as frontiers
from .astar import astar, path_cost, penalty
from .kinematic import _wrap
from .maze import Maze
from .pilot import pilot, taut
from .settings import NavigationConfig

Mode = Literal["target", "explore", "follow", "home", "arrived", "unreachable"]

# extra A* cost of a cell near the domain's edge, in cell steps: a path goes along the edge only where
# there is no other way (the start or the goal is there)
EDGE_PENALTY = 30.0


@dataclass(frozen=True)
class Decision:
    mode: Mode  # what the swimmer does now; "arrived" and "unreachable" end the trip
    pilot: np.ndarray | None  # the point to swim towards
    goal: np.ndarray | None  # target, frontier cell centre or start
    path: np.ndarray  # (p, 2) planned path, swimmer's cell first
    coverage: float  # fraction of the boundary length seen so far
    # distance from points (n, 2) to the nearest cell blocked by what has been seen (inf where nothing is);
    # for controllers that plan their own way along the path
    clearance: Callable[[np.ndarray], np.ndarray] | None = None
    # the path pulled taut (pilot.taut), start first; None: the path itself
    route: np.ndarray | None = None
    # the seen boundary markers near the swimmer, for controllers that predict what a wall does to it:
    # called with points (n, 2), their nearest markers (NaN rows where none is near); sectors() round a heading
    nearest: NearMarkers | None = None
    # distance from points to what the swimmer must keep off, measured to the seen boundary markers themselves
    # where one is near (the clearance elsewhere): for controllers whose berth is the wall's, not the cells'
    room: Callable[[np.ndarray], np.ndarray] | None = None


class Navigator:
    """Replans at every decision from what the swimmer has seen. With a target it goes there (unknown
    space counts as free); without one it explores by frontiers until the boundary is fully seen,
    then goes back to the start through known free space."""

    def __init__(
        self,
        world: World,
        start: np.ndarray,
        target: np.ndarray | None = None,
        config: NavigationConfig = NavigationConfig(),
    ):
        self.world = world
        self.config = config
        self.start = world.check_position(start, "start")
        # where "home" is: the start, or in a team the start it was given when it turned home (Team)
        self.home = self.start.copy()
        self.berth = -1  # which of a team's starts that is (-1: not given; a bell alone goes to its own)
        self.target = None if target is None else world.check_position(target, "target")
        self.sensor = Sensor(world, config.sensing)
        self.seen = SeenMap(self.sensor)
        self.maze = Maze(world.domain, config.maze)
        self.mode: Mode = "explore" if target is None else "target"
        self.excluded = np.zeros(self.maze.size, dtype=bool)  # frontier cells given up for good
        # frontier cells whose goal was chased `patience` decisions without getting closer: set aside while
        # other frontiers are left, chased again once none is. Given up for good, the one way on out of a
        # dead end where the fluid bell took long to turn round ended a test cave's exploration with 35% seen
        self.set_aside = np.zeros(self.maze.size, dtype=bool)
        self.goal_cell: int | None = None
        self.chased = 0  # decisions since the path to the goal last got shorter
        self.closest = np.inf  # shortest path to the goal so far, in cells
        self.exhausted = False  # exploration ended because no reachable frontier was left
        # home for this decision only: every reachable frontier is claimed by another bell of the team
        self.waiting = False
        self.followed: list[int] = []  # the path being followed, its goal cell last
        self.trail = np.full((4, 2), np.nan)  # where the swimmer was at the last four decisions, oldest first
        xmin, ymin, xmax, ymax = world.domain
        c = self.maze.centres
        edge = np.minimum.reduce([c[:, 0] - xmin, c[:, 1] - ymin, xmax - c[:, 0], ymax - c[:, 1]])
        self.edge_cost = np.where(edge < config.edge_clearance, EDGE_PENALTY, 0.0)

    def sense(self, position: np.ndarray) -> None:
        probes = self.maze.within(position, self.config.sensing.radius - self.config.frontier.observe_margin)
        sighting = self.sensor.look(position, self.maze.centres[probes])
        fresh = self.seen.add(sighting)
        self.maze.block(self.sensor.markers.points[fresh])
        self.maze.observe(probes[sighting.probes])
        self.maze.observe(self.maze.index(position)[None])

    def decide(self, position: np.ndarray) -> Decision:
        """One decision: sense from `position`, then replan."""
        position = np.asarray(position, dtype=float)
        self.sense(position)
        return self.plan(position)

    def heading(self, position: np.ndarray) -> float | None:
        """The direction the swimmer has moved in over the last period (radians), None before it has moved
        a tenth of d0 in one."""
        moved = np.asarray(position, dtype=float) - self.trail[0]
        if not np.isfinite(moved).all() or np.hypot(*moved) < 0.1 * D0:
            return None
        return float(np.arctan2(moved[1], moved[0]))

    def plan(self, position: np.ndarray, claims: frontiers.Claims | None = None,
             follow: tuple[np.ndarray, float] | None = None) -> Decision:
        """Goal, A* path and pilot from what has been seen so far. `claims`: the frontier goals other bells
        of a team hold (frontier.best); a bell alone has none.

        A bell whose reachable frontiers are all claimed waits for this decision (`waiting`) and explores
        again at a later decision when a frontier is free. With `follow` (a point and a distance: the
        nearest exploring bell of its team and how far behind it to keep) it waits behind that bell,
        swimming after it while farther than the distance and hovering within it; without, it waits at
        home (hovering once there)."""
        position = np.asarray(position, dtype=float)
        heading = self.heading(position)
        self.trail = np.vstack([self.trail[1:], position])
        if self.waiting:
            self.mode, self.waiting = "explore", False
        if self.mode == "explore" and self.seen.complete:
            self.mode = "home"
        here = int(self.maze.index(position))
        passable = self.maze.passable(unknown_free=self.mode == "target")
        cell_penalty = penalty(self.maze, self.config.cost) + self.edge_cost

        if self.mode == "explore":
            path = self._explore(position, here, passable, cell_penalty, claims, heading)
            if path is None:
                self.exhausted = not self.waiting
                self.mode = "home"
                if self.waiting and follow is not None:
                    followed = self._follow(position, here, passable, cell_penalty, *follow)
                    if followed is not None:
                        return followed
        if self.mode in ("target", "home"):
            goal = self.target if self.mode == "target" else self.home
            if np.hypot(*(goal - position)) <= self.config.goal_tolerance:
                if self.waiting:
                    return self._hover(position)
                return self._end("arrived", goal)
            path = astar(self.maze, here, int(self.maze.index(goal)), passable, cell_penalty)
            if path is None:
                return self._end("unreachable", goal)
            path = self._keep(path, here, passable, cell_penalty)
            points = self.maze.centres[path]
            points[-1] = goal
        else:
            path = self._keep(path, here, passable, cell_penalty)
            points = self.maze.centres[path]
            goal = points[-1]
        return self._steer(position, points, goal, passable)

    def _steer(self, position: np.ndarray, points: np.ndarray, goal: np.ndarray, passable: np.ndarray) -> Decision:
        """The decision along a planned path: the pilot on it, the route pulled taut, the walls near."""
        radius = self.pilot_reach
        walls = self.seen.walls_near(position, radius + self.config.sensing.marker_spacing)
        sight = self.config.cost.sight_clearance
        aim = pilot(self.maze, passable, position, points, radius, walls, goal, sight)
        route = taut(self.maze, passable, np.vstack([position, points[1:]]), walls, self.config.cost.route_clearance)
        if self.mode == "explore":
            route = lead_on(route, self.config.frontier.lead)
        return self._decision(self.mode, aim, goal, points, route, position)

    def _decision(self, mode: str, aim, goal, points, route, position: np.ndarray) -> Decision:
        """The decision with what the navigator knows of the walls near `position` for the controllers."""
        # a rollout swims some 3 d0 in its 24 periods and the wall effect reaches 2 d0 beyond
        nearest = self.seen.nearest_within(position, self.pilot_reach + 2 * D0)
        return Decision(mode, aim, goal, points, self.seen.coverage, self.clearance_at, route, nearest,
                        self.room_at(nearest))

    @property
    def pilot_reach(self) -> float:
        """The pilot's distance along the path (NavigationConfig.pilot_radius, or its default)."""
        return self.config.pilot_radius or max(self.config.sensing.radius, 4 * D0)

    def room_at(self, nearest: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
        """Distance from points to the nearest seen boundary marker that `nearest` knows (the markers near the
        bell), and the clearance where it knows none. A blocked cell's centre lies up to half a cell's
        diagonal off the wall through it, and a point's cell centre as far off the point, so the cells'
        clearance is off the wall's distance by up to half a d0 either way: more than a narrow corridor's play."""
        def room(xy: np.ndarray) -> np.ndarray:
            xy = np.asarray(xy, dtype=float)
            flat = xy.reshape(-1, 2)
            gap = np.hypot(*(flat - nearest(flat)).T)
            return np.where(np.isnan(gap), self.clearance_at(flat), gap).reshape(xy.shape[:-1])
        return room

    def clearance_at(self, xy: np.ndarray) -> np.ndarray:
        """Distance from each point to what the swimmer must keep off: the nearest blocked cell (cell
        centres) or the domain's edge, which bounds the fluid box and holds no wall (world units)."""
        xy = np.asarray(xy, dtype=float)
        xmin, ymin, xmax, ymax = self.world.domain
        edge = np.minimum.reduce([xy[..., 0] - xmin, xy[..., 1] - ymin, xmax - xy[..., 0], ymax - xy[..., 1]])
        return np.minimum(self.maze.clearance()[self.maze.index(xy)], edge)

    def _keep(self, fresh: list[int], here: int, passable: np.ndarray, cell_penalty: np.ndarray) -> list[int]:
        """The path to follow: `fresh` (this decision's A* path) when it passes every seen obstacle on the
        same side as the path followed so far; otherwise the old one, rejoined from `here`, unless `fresh`
        is cheaper by more than switch_margin.

        Round a symmetric obstacle the two sides cost nearly the same, and which one A* returns changes
        with the swimmer's cell; following the cheaper one at every decision sent the pilot from side to
        side and the swimmer, turning to each in turn, straight into the obstacle (evaluation layouts 1007,
        1016, 1018). The margin must exceed the cost noise of the greedy L1 search, which returns paths on
        one side whose costs differ by up to about 20% from one cell to the next.
        """
        old = self.followed
        if old and old[-1] == fresh[-1] and len(old) > 1:
            # rejoin the old path as far ahead as the sensor reaches: its own start, planned from where
            # the swimmer was, no longer is the way to its side from where the swimmer is now
            reach = np.sum((self.maze.centres[old] - self.maze.centres[here]) ** 2, axis=1)
            ahead = np.flatnonzero(reach <= self.config.sensing.radius**2)
            rejoin = int(ahead[-1]) if len(ahead) else int(np.argmin(reach))
            bridge = astar(self.maze, here, old[rejoin], passable, cell_penalty)
            if bridge is not None:
                kept = bridge + old[rejoin + 1:]
                margin = 1.0 + self.config.cost.switch_margin
                if not self._same_side(kept, fresh) and path_cost(self.maze, kept, passable, cell_penalty) <= (
                        margin * path_cost(self.maze, fresh, passable, cell_penalty)):
                    fresh = kept
        self.followed = list(fresh)
        return fresh

    def _same_side(self, a: list[int], b: list[int]) -> bool:
        """Whether paths a and b (same ends) pass every blocked cell on the same side: the loop of the two
        encloses none. An old path kept whatever its shape can hold the pilot on a staircase drawn before
        an obstacle was seen, and lead the swimmer back into it."""
        blocked = self.maze.centres[self.maze.blocked]
        if len(blocked) == 0 or a == b or len(a) + len(b) < 3:
            return True
        loop = shapely.make_valid(shapely.Polygon(np.vstack([self.maze.centres[a], self.maze.centres[b[::-1]]])))
        return not shapely.contains_xy(loop, blocked[:, 0], blocked[:, 1]).any()

    def _end(self, mode: Mode, goal: np.ndarray) -> Decision:
        self.mode = mode
        self.followed = []
        return Decision(mode, None, goal, np.zeros((0, 2)), self.seen.coverage)

    def _follow(self, position, here, passable, cell_penalty, leader: np.ndarray, distance: float) -> Decision | None:
        """A waiting bell after the bell it follows: hovering within `distance` of it, else swimming towards it
        (None where no way leads there: it waits at home instead)."""
        leader = np.asarray(leader, dtype=float)
        self.mode = "follow"
        if np.hypot(*(leader - position)) <= distance:
            self.followed = []
            here_point = position.copy()
            return self._decision("follow", here_point, leader, here_point[None], np.vstack([position, leader]),
                                  position)
        path = astar(self.maze, here, int(self.maze.index(leader)), passable, cell_penalty)
        if path is None:
            self.mode = "home"
            return None
        path = self._keep(path, here, passable, cell_penalty)
        points = self.maze.centres[path]
        points[-1] = leader
        return self._steer(position, points, leader, passable)

    def _hover(self, position: np.ndarray) -> Decision:
        """A waiting bell at home: it keeps there, the pilot on its start."""
        self.followed = []
        home = self.home.copy()
        return self._decision("home", home, home, home[None], np.vstack([position, home]), position)

    def _explore(self, position, here, passable, cell_penalty, claims=None, heading=None) -> list[int] | None:
        """Path to the current frontier goal, choosing a new one when it is cleared, reached or stale.

        With claims, the goal is also dropped when its cluster holds a claimed goal (two clusters merged:
        claims are made in bell order, so of the two bells the one planning later keeps its goal), and
        when every reachable frontier is claimed the bell waits (None, `waiting` set)."""
        config = self.config.frontier
        is_frontier = self._frontier_cells()
        costs = None
        while True:
            goal = self._review(position, is_frontier, claims)
            if goal is None:
                if costs is None:
                    costs, before = frontiers.path_costs(self.maze, here, passable, cell_penalty, predecessors=True)
                found = self._turned(self._frontiers(costs, is_frontier), before, position, heading)
                choice = frontiers.best(found, config, claims, self.maze.centres)
                if choice is None:
                    self.goal_cell = None
                    self.waiting = bool(claims) and any(np.isfinite(f.cost) for f in found)
                    return None
                goal = choice.goal
                self.chased, self.closest = 0, np.inf
            self.goal_cell = goal
            path = astar(self.maze, here, goal, passable, cell_penalty)
            if path is not None:
                self.chased += 1
                if len(path) < self.closest:
                    self.chased, self.closest = 0, len(path)
                return path
            self._blacklist(goal, self.excluded)  # no path leads there

    def _review(self, position, is_frontier, claims) -> int | None:
        """The goal cell still worth chasing, or None: given up when reached and set aside when stale (both with
        the frontier cells near it), dropped when cleared, given up or set aside, or (with claims) in a cluster
        holding a claimed goal."""
        goal = self.goal_cell
        if goal is None:
            return None
        config = self.config.frontier
        if is_frontier[goal]:
            if np.hypot(*(self.maze.centres[goal] - position)) <= config.arrive_radius:
                self._blacklist(goal, self.excluded)
            elif self.chased >= config.patience:
                self._blacklist(goal, self.set_aside)
        if not is_frontier[goal] or self.excluded[goal] or self.set_aside[goal]:
            return None
        if claims:
            labels = frontiers.cluster_labels(self.maze, self.excluded | self.set_aside, is_frontier)
            if np.isin(labels[list(claims.cells)], labels[goal]).any():
                return None
        return goal

    def _turned(self, found: list[frontiers.Frontier], before: np.ndarray, position: np.ndarray,
                heading: float | None) -> list[frontiers.Frontier]:
        """The frontiers with the turn priced (FrontierConfig.turn_cost): the angle between the swimmer's
        heading and its way to the goal, where that way first leaves 2 d0 of it."""
        weight = self.config.frontier.turn_cost
        if heading is None or weight == 0:
            return found
        priced = []
        for f in found:
            out = frontiers.way_out(before, f.goal, self.maze.centres, position, 2 * D0) if np.isfinite(f.cost) else None
            if out is not None:
                turn = abs(_wrap(np.arctan2(out[1] - position[1], out[0] - position[0]) - heading))
                f = replace(f, cost=f.cost + weight * turn / np.pi)
            priced.append(f)
        return priced

    def _frontier_cells(self) -> np.ndarray:
        """frontiers.frontier_cells of the maze, led to the boundary points not seen yet; the maze changes only
        when the swimmer senses, so a decision computes it once."""
        return frontiers.frontier_cells(self.maze, self.sensor.markers.points[~self.seen.seen])

    def _frontiers(self, costs: np.ndarray, is_frontier: np.ndarray) -> list[frontiers.Frontier]:
        """The frontier clusters not given up or set aside, with their goals and costs; unreachable ones are
        given up for good. With none reachable, what was set aside comes back."""
        while True:
            found = frontiers.frontiers(self.maze, costs, self.excluded | self.set_aside,
                                        self.config.frontier.goal_clearance, is_frontier)
            for unreachable in (f for f in found if not np.isfinite(f.cost)):
                self.excluded[unreachable.cells] = True
            if any(np.isfinite(f.cost) for f in found) or not self.set_aside.any():
                return found
            self.set_aside[:] = False  # nothing else is left: try the frontiers set aside again

    # --- for a team's allocation (planning.team) ------------------------------------------------
    def review(self, position: np.ndarray, claims: frontiers.Claims | None = None) -> int | None:
        """Keep or drop the frontier goal as the next plan() would (its goal_cell afterwards)."""
        self.goal_cell = self._review(np.asarray(position, dtype=float), self._frontier_cells(), claims)
        return self.goal_cell

    def options(self, position: np.ndarray) -> list[frontiers.Frontier]:
        """The reachable frontier clusters, priced by the path from `position` as plan() prices them."""
        here = int(self.maze.index(np.asarray(position, dtype=float)))
        passable = self.maze.passable(unknown_free=False)
        cell_penalty = penalty(self.maze, self.config.cost) + self.edge_cost
        costs, before = frontiers.path_costs(self.maze, here, passable, cell_penalty, predecessors=True)
        position = np.asarray(position, dtype=float)
        found = [f for f in self._frontiers(costs, self._frontier_cells()) if np.isfinite(f.cost)]
        return self._turned(found, before, position, self.heading(position))

    def assign(self, cell: int) -> None:
        """Take `cell` as the new frontier goal (a team's allocation chose it)."""
        self.goal_cell = int(cell)
        self.chased, self.closest = 0, np.inf

    def _blacklist(self, cell: int, mask: np.ndarray) -> None:
        """Mark `cell` and the cells within blacklist_radius of it in `mask` (excluded or set_aside)."""
        mask[cell] = True
        mask[self.maze.within(self.maze.centres[cell], self.config.frontier.blacklist_radius)] = True

    # --- checkpoint --------------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Everything decide() reads that sensing and planning have changed, as arrays (for a checkpoint)."""
        return {
            "seen": self.seen.seen.copy(), "blocked": self.maze.blocked.copy(), "observed": self.maze.observed.copy(),
            "excluded": self.excluded.copy(), "set_aside": self.set_aside.copy(), "goal_cell": np.array(-1 if self.goal_cell is None else self.goal_cell),
            "chased": np.array(self.chased), "closest": np.array(self.closest, dtype=float),
            "exhausted": np.array(self.exhausted), "mode": np.array(self.mode),
            "followed": np.array(self.followed, dtype=np.int64), "waiting": np.array(self.waiting),
            "home": self.home.copy(), "berth": np.array(self.berth), "trail": self.trail.copy(),
        }

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Continue from state(): the next decide() gives what it would have given without the stop."""
        for name, now in (("seen", self.seen.seen), ("blocked", self.maze.blocked), ("observed", self.maze.observed),
                          ("excluded", self.excluded)):
            if np.shape(state[name]) != now.shape:
                raise ValueError(f"navigator state: {name} has shape {np.shape(state[name])}, expected {now.shape}")
        self.seen.seen = np.asarray(state["seen"], dtype=bool).copy()
        self.maze.blocked = np.asarray(state["blocked"], dtype=bool).copy()
        self.maze.observed = np.asarray(state["observed"], dtype=bool).copy()
        self.maze._clearance = None
        self.excluded = np.asarray(state["excluded"], dtype=bool).copy()
        self.set_aside = (np.asarray(state["set_aside"], dtype=bool).copy() if "set_aside" in state
                          else np.zeros_like(self.excluded))
        goal = int(state["goal_cell"])
        self.goal_cell = None if goal < 0 else goal
        self.chased = int(state["chased"])
        self.closest = float(state["closest"])
        self.exhausted = bool(state["exhausted"])
        self.home = np.asarray(state["home"], dtype=float).copy() if "home" in state else self.start.copy()
        self.berth = int(state.get("berth", -1))
        self.mode = str(state["mode"])
        self.followed = [int(c) for c in state.get("followed", ())]
        self.waiting = bool(state.get("waiting", False))
        self.trail = np.asarray(state["trail"], dtype=float).copy() if "trail" in state else np.full((4, 2), np.nan)


def lead_on(route: np.ndarray, lead: float) -> np.ndarray:
    """The route with a point `lead` past its end, straight along its last leg (unchanged with one point)."""
    if lead <= 0 or len(route) < 2:
        return route
    leg = route[-1] - route[-2]
    length = np.hypot(*leg)
    if length == 0:
        return route
    return np.vstack([route, route[-1] + lead * leg / length])

