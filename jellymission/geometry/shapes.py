"""Constructors for the shapes a world is made of, and coercion of user input into polygons."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import LinearRing, LineString, Polygon
from shapely.geometry.base import BaseGeometry

from ..errors import GeometryError

# A circle of radius d0 at this resolution deviates from the true circle by
# about 1e-4 d0, well below any solver spacing.
CIRCLE_SEGMENTS = 64


def circle(centre: Sequence[float], radius: float) -> Polygon:
    return shapely.Point(centre).buffer(radius, quad_segs=CIRCLE_SEGMENTS // 4)


def box(xmin: float, ymin: float, xmax: float, ymax: float) -> Polygon:
    return shapely.box(xmin, ymin, xmax, ymax)


def wall(start: Sequence[float], end: Sequence[float]) -> LineString:
    return LineString([start, end])


def as_polygon(shape: BaseGeometry | Sequence[Sequence[float]], source: str) -> Polygon:
    """A Polygon from a Polygon, a closed ring or a list of (x, y) vertices (closed implicitly)."""
    if isinstance(shape, Polygon):
        polygon = shape
    elif isinstance(shape, LinearRing):
        polygon = Polygon(shape)
    elif isinstance(shape, LineString):
        first, last = np.asarray(shape.coords[0]), np.asarray(shape.coords[-1])
        gap = float(np.hypot(*(last - first)))
        if gap > 0.0:
            raise GeometryError(
                source, f"open LineString (its ends are {gap:.4g} apart); a cave or obstacle must be closed"
            )
        polygon = Polygon(shape.coords)
    elif isinstance(shape, BaseGeometry):
        raise GeometryError(source, f"a {shape.geom_type} is not a closed shape; give a Polygon or a closed ring")
    else:
        points = np.asarray(shape, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 3:
            raise GeometryError(source, f"a point list must be (n >= 3, 2), got shape {points.shape}")
        polygon = Polygon(points)
    if not shapely.is_valid(polygon):
        raise GeometryError(source, f"invalid polygon: {shapely.is_valid_reason(polygon)}")
    if polygon.is_empty or polygon.area <= 0.0:
        raise GeometryError(source, "polygon has no area")
    return polygon
