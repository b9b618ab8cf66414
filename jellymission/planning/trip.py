"""A trip: the navigator and the kinematic swimmer stepped decision by decision, and what came of it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import World
from ..scales import D0, PERIOD
from .kinematic import KinematicConfig, KinematicSwimmer
from .navigator import Decision, NavigationConfig, Navigator


@dataclass
class TripResult:
    mode: str  # last mode: "arrived", "unreachable", or the mode still running when time ran out
    reached: bool  # arrived at the target (target trips) or back home (exploration trips)
    t_over_T: float  # time at the end, in periods
    explored_at_T: float | None  # time the boundary was fully seen, in periods
    path_length_d0: float
    coverage: float
    crossings: int  # swimmer moves refused because they would have touched or crossed a wall
    contacts: int  # swimmer moves refused because the body would have pressed into a wall
    min_wall_distance_d0: float
    exhausted: bool  # exploration stopped because no reachable frontier was left
    track: np.ndarray = field(repr=False)  # (s, 2) positions, every sub-step
    decisions: list[Decision] = field(repr=False, default_factory=list)


def kinematic_trip(
    world: World,
    start,
    target=None,
    heading: float = np.pi / 2,
    max_periods: float = 600.0,
    navigation: NavigationConfig = NavigationConfig(),
    swimmer: KinematicConfig = KinematicConfig(),
    keep_decisions: bool = False,
) -> TripResult:
    """Explore (no target) and come home, or go to the target, with the kinematic swimmer."""
    navigator = Navigator(world, start, target, navigation)
    body = KinematicSwimmer(world, navigator.start, heading, swimmer)
    decisions = []
    explored_at = None
    nearest = world.wall_distance(body.position)
    decision = navigator.decide(body.position)
    while body.time < max_periods * PERIOD and decision.pilot is not None:
        if explored_at is None and navigator.seen.complete:
            explored_at = body.time / PERIOD
        if keep_decisions:
            decisions.append(decision)
        body.advance(decision.pilot)
        nearest = min(nearest, world.wall_distance(body.position))
        decision = navigator.decide(body.position)
    if explored_at is None and navigator.seen.complete:
        explored_at = body.time / PERIOD
    if keep_decisions:
        decisions.append(decision)
    track = np.asarray(body.track)
    steps = np.diff(track, axis=0)
    return TripResult(
        mode=decision.mode,
        reached=decision.mode == "arrived",
        t_over_T=body.time / PERIOD,
        explored_at_T=explored_at,
        path_length_d0=float(np.sum(np.hypot(steps[:, 0], steps[:, 1])) / D0),
        coverage=navigator.seen.coverage,
        crossings=body.crossings,
        contacts=body.contacts,
        min_wall_distance_d0=nearest / D0,
        exhausted=navigator.exhausted,
        track=track,
        decisions=decisions,
    )
