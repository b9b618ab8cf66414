"""A team of bells exploring together: one navigator per bell, maps pooled among the bells that can talk,
and the frontiers split among them (coordinated exploration, Burgard et al. 2005)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..geometry import World
from ..scales import D0
from . import frontier as frontiers
from .astar import penalty
from .frontier import Claims
from .navigator import Decision, Navigator
from .settings import NavigationConfig, TeamConfig


class Team:
    """The navigators of N bells. At every decision each bell senses into its own map, and the maps of the
    bells that can talk (within communication_range of each other, directly or through others) are pooled.
    Then, in each group of bells that can talk, the frontiers are allocated (Burgard et al. 2005):

    1. every exploring bell, in bell order, keeps or drops its goal as a lone bell does (cleared, reached,
       stale), and drops it too when its cluster holds another bell's goal: of two bells whose clusters
       merged, the one later in order keeps its goal;
    2. the bells left without a goal take new ones greedily: of all (bell, cluster) pairs, the one with
       the lowest path cost - utility (frontier.score) first, the lower bell index on a tie; a cluster
       holding a goal already held is not eligible, and a cluster's gain is discounted near the goals
       held (frontier.best); a bell for which no eligible cluster is left waits at home for this decision.

    Last, the active bells plan in bell order, each with the goals the others of its group hold as claims.
    A bell alone, or a team of one, plans exactly as a Navigator does.

    The other bells are moving obstacles for a controller's clearance, not walls for the maze."""

    def __init__(self, world: World, starts: list[np.ndarray], targets: list[np.ndarray | None] | None = None,
                 config: NavigationConfig = NavigationConfig(), team: TeamConfig = TeamConfig()):
        if not 1 <= len(starts) <= 8:
            raise ValueError(f"team: {len(starts)} bells, expected 1 to 8")
        targets = [None] * len(starts) if targets is None else list(targets)
        if len(targets) != len(starts):
            raise ValueError(f"team: {len(targets)} targets for {len(starts)} bells")
        self.world = world
        self.config = team
        self.navigators = [Navigator(world, start, target, config) for start, target in zip(starts, targets)]
        self.discount_radius = config.sensing.radius if team.discount_radius is None else team.discount_radius

    def __len__(self) -> int:
        return len(self.navigators)

    def groups(self, positions: list[np.ndarray]) -> np.ndarray:
        """The group (int per bell, the lowest bell index in it) of bells that can talk to each other."""
        group = np.arange(len(self))
        reach = self.config.communication_range
        if reach is None:
            return np.zeros(len(self), dtype=np.int64)
        xy = np.asarray(positions, dtype=float)
        near = np.sum((xy[:, None] - xy[None]) ** 2, axis=2) <= reach * reach
        changed = True
        while changed:  # spread the lowest index through the links (N <= 8)
            spread = np.where(near, group[None, :], len(self)).min(axis=1)
            changed = bool((spread != group).any())
            group = spread
        return group

    def decide(self, positions: list[np.ndarray], active: list[bool]) -> list[Decision | None]:
        """One decision for every bell: sense (all bells), pool, plan (active bells; None for the others)."""
        positions = [np.asarray(p, dtype=float) for p in positions]
        if len(positions) != len(self) or len(active) != len(self):
            raise ValueError(f"team: {len(positions)} positions and {len(active)} flags for {len(self)} bells")
        for navigator, position in zip(self.navigators, positions):
            navigator.sense(position)
        group = self.groups(positions)
        for label in np.unique(group):
            self._pool([self.navigators[i] for i in np.flatnonzero(group == label)])
            members = [int(i) for i in np.flatnonzero(group == label) if active[i]]
            if len(members) > 1:
                self._allocate(members, positions)
        self._berths(active, positions)
        decisions: list[Decision | None] = [None] * len(self)
        for i, navigator in enumerate(self.navigators):
            if not active[i]:
                continue
            mates = [j for j in range(len(self)) if j != i and group[j] == group[i] and active[j]]
            held = self._held(mates)
            decision = navigator.plan(positions[i], Claims(held, self.discount_radius) if held else None,
                                      self._leader(i, mates, positions))
            if len(self) > 1:
                others = np.array([p for j, p in enumerate(positions) if j != i])
                decision = replace(decision, clearance=_keep_off(navigator.clearance_at, others),
                                   room=None if decision.room is None else _keep_off(decision.room, others))
            decisions[i] = decision
        return decisions

    def _berths(self, active: list[bool], positions: list[np.ndarray]) -> None:
        """The homes of the bells going home. The team's starts are its berths. A bell going home heads for
        the nearest berth no bell has taken; once within sight of it (the sensing radius) it takes the
        free berth farthest from it along the way, and keeps it. In a corridor the first bell back then
        goes deepest and none waits behind one parked in its way: sent each to its own start, the fork
        cave's bells were held behind one parked at its start in the trunk (2.3 d0 wide) for 46 T, and
        given berths in bell order as they turned home together, the nearest parked at the outermost and
        held the others some 30 T; berths dealt afresh at every decision swapped back and forth and sent
        bells across caves (kinematic, 3 bells: up to 60 T later home)."""
        if len(self) == 1 or any(n.target is not None for n in self.navigators):
            return
        for i, n in enumerate(self.navigators):
            if not active[i] or n.berth >= 0 or not (n.seen.complete or (n.mode == "home" and not n.waiting)):
                continue
            free = [b for b in range(len(self)) if b not in {m.berth for m in self.navigators if m.berth >= 0}]
            starts = np.array([self.navigators[b].start for b in free])
            near = int(np.argmin(np.hypot(*(starts - positions[i]).T)))
            if np.hypot(*(starts[near] - positions[i])) > n.config.sensing.radius:
                n.home = starts[near].copy()  # on its way: towards the nearest free berth, not yet taken
                continue
            maze = n.maze
            cost = frontiers.path_costs(maze, int(maze.index(positions[i])), maze.passable(unknown_free=False),
                                        penalty(maze, n.config.cost) + n.edge_cost)
            reach = [float(cost[int(maze.index(p))]) for p in starts]
            k = max(range(len(free)), key=lambda k: (np.isfinite(reach[k]), reach[k] if np.isfinite(reach[k]) else 0.0, -k))
            n.berth, n.home = free[k], starts[k].copy()

    def _leader(self, i: int, mates: list[int], positions: list[np.ndarray]) -> tuple[np.ndarray, float] | None:
        """Whom bell i waits behind when every frontier it could reach is taken: the nearest teammate
        exploring a frontier, and how far behind it to keep (None: it waits at home)."""
        distance = self.config.follow_distance
        exploring = [j for j in mates if self.navigators[j].mode == "explore" and self.navigators[j].goal_cell is not None]
        if not distance or not exploring:
            return None
        j = min(exploring, key=lambda j: float(np.hypot(*(positions[j] - positions[i]))))
        return positions[j], distance

    def _held(self, bells: list[int]) -> tuple[int, ...]:
        """The frontier goals these bells hold (exploring, or about to explore again)."""
        return tuple(self.navigators[j].goal_cell for j in bells if self.navigators[j].goal_cell is not None
                     and (self.navigators[j].mode == "explore" or self.navigators[j].waiting))

    def _allocate(self, members: list[int], positions: list[np.ndarray]) -> None:
        """Steps 1 and 2 of the class docstring for one group of active bells."""
        explorers = [i for i in members if (self.navigators[i].mode == "explore" or self.navigators[i].waiting)
                     and not self.navigators[i].seen.complete]
        for i in explorers:
            held = self._held([j for j in explorers if j != i])
            self.navigators[i].review(positions[i], Claims(held, self.discount_radius) if held else None)
        needing = [i for i in explorers if self.navigators[i].goal_cell is None]
        options = {i: self.navigators[i].options(positions[i]) for i in needing}
        centres = self.navigators[0].maze.centres
        config = self.navigators[0].config.frontier
        while needing:
            claims = Claims(self._held(explorers), self.discount_radius)
            pick = None
            for i in needing:
                choice = frontiers.best(options[i], config, claims, centres)
                if choice is not None:
                    value = frontiers.score(choice, config, claims, centres)
                    if pick is None or value < pick[0]:
                        pick = (value, i, choice)
            if pick is None:
                return
            _, i, choice = pick
            self.navigators[i].assign(choice.goal)
            needing.remove(i)

    @staticmethod
    def _pool(navigators: list[Navigator]) -> None:
        if len(navigators) < 2:
            return
        seen = np.logical_or.reduce([n.seen.seen for n in navigators])
        blocked = np.logical_or.reduce([n.maze.blocked for n in navigators])
        observed = np.logical_or.reduce([n.maze.observed for n in navigators])
        for n in navigators:
            if not np.array_equal(n.maze.blocked, blocked):
                n.maze._clearance = None
            n.seen.seen[:] = seen
            n.maze.blocked[:] = blocked
            n.maze.observed[:] = observed

    # --- what the team has seen ------------------------------------------------------------------
    def seen_union(self) -> np.ndarray:
        """bool per boundary marker: seen by any bell."""
        return np.logical_or.reduce([n.seen.seen for n in self.navigators])

    @property
    def coverage(self) -> float:
        """Fraction of the boundary length seen by any bell, 0..1."""
        weights = self.navigators[0].sensor.markers.weights
        total = weights.sum()
        return float(weights[self.seen_union()].sum() / total) if total > 0 else 1.0

    @property
    def complete(self) -> bool:
        return bool(self.seen_union().all())

    # --- checkpoint --------------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Every navigator's state, its keys prefixed bell0., bell1., ..."""
        return {f"bell{i}.{k}": v for i, n in enumerate(self.navigators) for k, v in n.state().items()}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Continue from state(): the next decide() gives what it would have given without the stop."""
        bells = {k.split(".", 1)[0] for k in state}
        if bells != {f"bell{i}" for i in range(len(self))}:
            raise ValueError(f"team state: entries for {', '.join(sorted(bells))}; expected bell0 to bell{len(self) - 1}")
        for i, navigator in enumerate(self.navigators):
            prefix = f"bell{i}."
            navigator.restore({k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})


def _keep_off(clearance, others: np.ndarray):
    """The clearance function with the other bells as obstacles: the distance to the nearest other bell's
    mass centre less one bell diameter (two bells touch when their centres are D0 apart), at least 0."""
    def combined(xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        gap = np.sqrt(np.min(np.sum((xy[..., None, :] - others) ** 2, axis=-1), axis=-1)) - D0
        return np.minimum(clearance(xy), np.maximum(gap, 0.0))
    return combined
