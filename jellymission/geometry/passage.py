"""The narrowest passage of a free region: the widest disc that can still reach every part of it."""

from __future__ import annotations

from collections.abc import Sequence

import shapely
from shapely.geometry import Point, Polygon


def usable(free: Polygon, width: float, points: Sequence[Sequence[float]] = ()) -> bool:
    """True when a disc of diameter `width` can move between all parts of `free` (its erosion is one
    piece) and can sit at each of `points` (the start: a dead-end entrance is a passage too)."""
    core = free.buffer(-width / 2)
    if core.is_empty or shapely.get_num_geometries(core) != 1:
        return False
    return all(core.covers(Point(p)) for p in points)


def narrowest_width(free: Polygon, points: Sequence[Sequence[float]] = (), tolerance: float = 1e-4) -> float:
    """Largest width for which `free` stays usable, found by bisection on the erosion radius."""
    low = 0.0
    high = 2.0 * float(shapely.maximum_inscribed_circle(free, tolerance).length)
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if usable(free, middle, points) else (low, middle)
    return low
