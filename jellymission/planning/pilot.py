"""The pilot: the point on the path, in line of sight, nearest to distance R; the target itself when close.
And the route: the path pulled taut, for controllers that follow the whole path."""

from __future__ import annotations

import numpy as np

from ..geometry.occlusion import hidden
from .maze import Maze


def line_of_sight(
    maze: Maze, passable: np.ndarray, eye: np.ndarray, points: np.ndarray, walls: np.ndarray,
    need: np.ndarray | None = None,
) -> np.ndarray:
    """(m,) bool: the line eye -> point crosses none of the seen `walls` ((k, 2, 2) segments) and, past
    the first cell and a half, runs through `passable` cells only, and with `need` ((m,), world units)
    through cells at least need[i] from a blocked one.

    The start is spared because a swimmer brushing a wall has blocked cells right beside it; the exact
    wall segments still forbid any line through that wall.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    offset = points - eye
    length = np.sqrt(np.sum(offset**2, axis=1))
    # Samples at a quarter cell cannot step over a cell the line passes through by more than that.
    count = max(2, int(np.ceil(length.max() / (maze.cell / 4))) + 1)
    t = np.linspace(0.0, 1.0, count)
    samples = eye + offset[:, None, :] * t[None, :, None]
    near = t[None, :] * length[:, None] < 1.5 * maze.cell
    cells = maze.index(samples)
    ok = passable[cells]
    if need is not None:
        ok &= maze.clearance()[cells] >= np.asarray(need, dtype=float)[:, None] - 1e-9
    clear = (ok | near).all(axis=1)
    clear[clear] = ~hidden(eye, points[clear], walls)
    return clear


def pilot(
    maze: Maze,
    passable: np.ndarray,
    eye: np.ndarray,
    path: np.ndarray,
    radius: float,
    walls: np.ndarray,
    target: np.ndarray | None = None,
    clearance: float = 0.0,
) -> np.ndarray:
    """Pilot point for the swimmer at `eye` following `path` ((p, 2) cell centres, start first).

    Candidates lie within `radius` so that the line to the pilot is one the sensor has checked; of those
    in line of sight, the one nearest to `radius`, the later one on the path when two tie. The line of
    sight may only cross cells at least `clearance` from a blocked cell, so that it does not shave corners.
    """
    eye = np.asarray(eye, dtype=float)
    passable = passable & (maze.clearance() >= clearance)
    if target is not None:
        target = np.asarray(target, dtype=float)
        if np.hypot(*(target - eye)) <= radius and line_of_sight(maze, passable, eye, target[None], walls)[0]:
            return target
    fallback = path[min(1, len(path) - 1)]
    distance = np.sqrt(np.sum((path - eye) ** 2, axis=1))
    # not the swimmer's own cell: a pilot that near held the preview's point still against a wall for good
    candidates = np.flatnonzero((distance <= radius) & (distance >= maze.cell))
    if len(candidates) == 0:
        return fallback
    visible = candidates[line_of_sight(maze, passable, eye, path[candidates], walls)]
    if len(visible) == 0:
        return fallback
    gap = np.abs(distance[visible] - radius)
    return path[visible[::-1][np.argmin(gap[::-1])]]


def taut(
    maze: Maze, passable: np.ndarray, path: np.ndarray, walls: np.ndarray, clearance: float = 0.0
) -> np.ndarray:
    """The path pulled taut: from its start, the furthest later point in line of sight (through cells at
    least `clearance` from blocked ones, as for the pilot), from there the next, to the end.

    A* on the 8-connected maze returns staircases at 45-degree steps; a controller that scores progress
    along the path reads the first stair as the way to go. Right after an obstacle is seen, the stair
    can point away from the pilot (external_flow, docs/history.md).

    A leg keeps `clearance` from blocked cells. Where that leaves no leg beyond the path's next point, a
    leg keeps as much as the stretch of path it replaces keeps: never nearer a wall than the path itself.
    With `clearance` alone, a corridor narrower than twice it (the explore caves' 2.3 d0 ones, whose best
    cells lie 0.7-1 d0 from a blocked one, against 1.5 d0) had no leg in sight, and the route was the
    staircase itself: 45-degree stairs and, led on past the goal along the last stair
    (navigator.lead_on), a point beside the corridor that hopped from wall to wall between decisions;
    the bell followed it, weaving. Only as the fallback: past an obstacle in open water the path keeps
    some 1.41 d0, and legs held to that instead of `clearance` moved the suite's single-obstacle pin
    (instance 1004) from 24.25 to 32.25 T.
    """
    if len(path) < 3:
        return np.asarray(path, dtype=float)
    own = maze.clearance()[maze.index(np.asarray(path, dtype=float))]
    corners, a = [0], 0
    while a < len(path) - 1:
        later = np.arange(a + 1, len(path))
        seen = later[line_of_sight(maze, passable, path[a], path[later], walls, np.full(len(later), clearance))]
        if len(seen) == 0 or seen[-1] <= a + 1:
            # no leg beyond the next stair: in a passage narrower than twice the clearance
            need = np.minimum(clearance, np.minimum.accumulate(own[a + 1:]))
            seen = later[line_of_sight(maze, passable, path[a], path[later], walls, need)]
        a = int(seen[-1]) if len(seen) else a + 1
        corners.append(a)
    return np.asarray(path, dtype=float)[corners]
