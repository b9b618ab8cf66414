"""The narrowest passage of a free region: the widest disc that can still reach every part of it."""

from __future__ import annotations

import shapely
from shapely.geometry import Polygon


def usable(free: Polygon, width: float) -> bool:
    """True when a disc of diameter `width` can move between all parts of `free` (its erosion is one piece)."""
    core = free.buffer(-width / 2)
    return not core.is_empty and shapely.get_num_geometries(core) == 1


def narrowest_width(free: Polygon, tolerance: float = 1e-4) -> float:
    """Largest width for which `free` stays usable, found by bisection on the erosion radius."""
    low = 0.0
    high = 2.0 * float(shapely.maximum_inscribed_circle(free, tolerance).length)
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if usable(free, middle) else (low, middle)
    return low
