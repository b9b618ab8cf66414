"""The pilot: the point on the path, in line of sight, nearest to distance R; the target itself when close.
And the route: the path pulled taut, for controllers that follow the whole path."""

from __future__ import annotations

import numpy as np

from ..geometry.occlusion import hidden
from .maze import Maze


def line_of_sight(
    maze: Maze, passable: np.ndarray, eye: np.ndarray, points: np.ndarray, walls: np.ndarray
) -> np.ndarray:
    """(m,) bool: the line eye -> point crosses none of the seen `walls` ((k, 2, 2) segments) and, past
    the first cell and a half, runs through `passable` cells only.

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
    clear = (passable[maze.index(samples)] | near).all(axis=1)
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
    can point away from the pilot (external_flow, docs/history.md). Where no later point is in sight (a
    passage narrower than twice the clearance), the route keeps the path's own next point.
    """
    if len(path) < 3:
        return np.asarray(path, dtype=float)
    passable = passable & (maze.clearance() >= clearance)
    corners, a = [0], 0
    while a < len(path) - 1:
        later = np.arange(a + 1, len(path))
        seen = later[line_of_sight(maze, passable, path[a], path[later], walls)]
        a = int(seen[-1]) if len(seen) else a + 1
        corners.append(a)
    return np.asarray(path, dtype=float)[corners]
