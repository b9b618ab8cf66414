"""The World: domain, cave, obstacles and walls as Shapely geometry, validated when it is built."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import cached_property
from pathlib import Path

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from ..errors import GeometryError
from ..scales import D0
from . import markers, passage
from .io import read_shapes
from .shapes import as_polygon

PAPER_DOMAIN = (0.0, 0.0, 3.2, 3.2)
# Two bell diameters: room to pass with the bell's wake; the paper's narrow cave entrance is of that order.
MIN_PASSAGE = 2 * D0
BELL_RADIUS = D0 / 2

Bounds = tuple[float, float, float, float]


class World:
    """Immutable geometry of one navigation domain; every shape is checked when the world is built.

    `cave` (optional) is the closed region the swimmer lives in; its holes count as obstacles.
    `obstacles` are closed shapes the swimmer goes around, `walls` straight or bent lines.
    """

    def __init__(
        self,
        domain: Bounds = PAPER_DOMAIN,
        cave: BaseGeometry | Sequence[Sequence[float]] | None = None,
        obstacles: Iterable[BaseGeometry | Sequence[Sequence[float]]] = (),
        walls: Iterable[LineString] = (),
        start: Sequence[float] | None = None,
        target: Sequence[float] | None = None,
        source: str = "<world>",
        min_passage: float = MIN_PASSAGE,
    ):
        self.source = source
        xmin, ymin, xmax, ymax = (float(v) for v in domain)
        if not (xmax > xmin and ymax > ymin):
            raise GeometryError(source, f"domain {domain} is empty; give (xmin, ymin, xmax, ymax)")
        self.domain: Bounds = (xmin, ymin, xmax, ymax)
        self.domain_polygon = shapely.box(*self.domain)
        self.cave = None if cave is None else as_polygon(cave, f"{source} (cave)")
        self.obstacles = tuple(as_polygon(o, f"{source} (obstacle {i})") for i, o in enumerate(obstacles))
        self.walls = tuple(self._wall(w, i) for i, w in enumerate(walls))
        self.min_passage = float(min_passage)
        self._check_inside()
        self._check_overlaps()
        self.start = None if start is None else self.check_position(start, "start")
        self.target = None if target is None else self.check_position(target, "target")
        where = [p for p in (self.start,) if p is not None]
        if self.cave is not None and not passage.usable(self.free, self.min_passage, where):
            width = passage.narrowest_width(self.free, where)
            raise GeometryError(
                source,
                f"passage narrower than the swimmer can use: narrowest width {width:.3g} "
                f"({width / D0:.3g} d0) < {self.min_passage:.4g} ({self.min_passage / D0:.3g} d0)",
            )

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        domain: Bounds | None = None,
        obstacles_file: bool = False,
        **kwargs,
    ) -> World:
        """A world from a GeoJSON/WKT file; unlabelled polygons are the cave unless `obstacles_file`.

        Roles come from each feature's `properties.role`: cave, obstacle, wall, start, target.
        The domain is, in order: the argument, the GeoJSON `bbox`, the shapes' bounds plus R = 4 d0.
        """
        source = str(path)
        drawing = read_shapes(path)
        found: dict[str, list[BaseGeometry]] = {role: [] for role in ("cave", "obstacle", "wall", "start", "target")}
        for shape in drawing.shapes:
            role = shape.role
            if role is None:
                if isinstance(shape.geometry, Point):
                    role = "start"
                elif isinstance(shape.geometry, LineString) and not shape.geometry.is_closed and obstacles_file:
                    role = "wall"
                else:
                    role = "obstacle" if obstacles_file else "cave"
            found[role].append(shape.geometry)
        if len(found["cave"]) > 1:
            raise GeometryError(source, f"{len(found['cave'])} caves in one file; a world holds one cave")
        for role in ("start", "target"):
            if len(found[role]) > 1:
                raise GeometryError(source, f"{len(found[role])} {role} points; give at most one")
            if found[role] and not isinstance(found[role][0], Point):
                raise GeometryError(source, f"the {role} must be a Point, got a {found[role][0].geom_type}")
        cave = found["cave"][0] if found["cave"] else None
        if cave is None and not found["obstacle"] and not found["wall"]:
            raise GeometryError(source, "no cave, obstacle or wall in the file")
        if domain is None:
            domain = drawing.bbox
        if domain is None:
            extent = shapely.GeometryCollection(found["cave"] + found["obstacle"] + found["wall"])
            xmin, ymin, xmax, ymax = extent.bounds
            margin = 4 * D0
            domain = (xmin - margin, ymin - margin, xmax + margin, ymax + margin)
        start, target = kwargs.pop("start", None), kwargs.pop("target", None)
        if start is None and found["start"]:
            start = found["start"][0].coords[0]
        if target is None and found["target"]:
            target = found["target"][0].coords[0]
        return cls(domain=domain, cave=cave, obstacles=found["obstacle"], walls=found["wall"],
                   start=start, target=target, source=source, **kwargs)

    def _wall(self, line: BaseGeometry, number: int) -> LineString:
        if not isinstance(line, LineString) or line.length <= 0.0:
            raise GeometryError(self.source, f"wall {number} must be a LineString of positive length")
        return line

    def _check_inside(self) -> None:
        named = ([("the cave", self.cave)] if self.cave is not None else []) + [
            (f"obstacle {i}", o) for i, o in enumerate(self.obstacles)
        ] + [(f"wall {i}", w) for i, w in enumerate(self.walls)]
        for name, geometry in named:
            if not self.domain_polygon.covers(geometry):
                raise GeometryError(
                    self.source,
                    f"{name} (bounds {_fmt(geometry.bounds)}) leaves the domain {_fmt(self.domain)}",
                )

    def _check_overlaps(self) -> None:
        if self.cave is None or not self.obstacles:
            return
        for i, obstacle in enumerate(self.obstacles):
            if not self.cave.contains(obstacle):
                raise GeometryError(self.source, f"obstacle {i} is not strictly inside the cave")

    @cached_property
    def free(self) -> Polygon:
        """Where the swimmer's centre may be: the cave (or the domain) minus every obstacle."""
        region = self.cave if self.cave is not None else self.domain_polygon
        if self.obstacles:
            region = region.difference(shapely.union_all(self.obstacles))
        return region

    @cached_property
    def boundary_lines(self) -> tuple[LineString, ...]:
        """Every boundary the swimmer can see or hit: rings of the cave and obstacles, and the walls."""
        rings: list[LineString] = []
        for polygon in ([self.cave] if self.cave is not None else []) + list(self.obstacles):
            rings.append(LineString(polygon.exterior.coords))
            rings.extend(LineString(hole.coords) for hole in polygon.interiors)
        return tuple(rings) + self.walls

    @cached_property
    def boundary_length(self) -> float:
        return float(sum(line.length for line in self.boundary_lines))

    @cached_property
    def _boundary(self) -> BaseGeometry:
        union = shapely.MultiLineString(list(self.boundary_lines)) if self.boundary_lines else shapely.MultiLineString()
        shapely.prepare(union)
        return union

    def markers(self, spacing: float) -> markers.Markers:
        return markers.sample(self.boundary_lines, spacing)

    def boundary_points(self, spacing: float) -> np.ndarray:
        """(n, 2) float64 markers at most `spacing` apart along every boundary (for the IB solver)."""
        return self.markers(spacing).points

    def crosses(self, a: Sequence[float], b: Sequence[float]) -> bool:
        """True when the straight move from a to b touches or crosses any boundary."""
        return bool(self._boundary.intersects(LineString([a, b])))

    def wall_distance(self, point: Sequence[float]) -> float:
        return float(self._boundary.distance(Point(point))) if self.boundary_lines else float("inf")

    def away_from_wall(self, point: Sequence[float]) -> np.ndarray | None:
        """The unit vector from the nearest boundary point to `point`; None with no boundary or on it."""
        if not self.boundary_lines:
            return None
        near, _ = shapely.ops.nearest_points(self._boundary, Point(point))
        away = np.asarray(point, dtype=float) - np.array([near.x, near.y])
        length = float(np.hypot(*away))
        return away / length if length > 0 else None

    def width_across(self, point: Sequence[float], heading: float, reach: float) -> float:
        """The water's width through `point` square to `heading` (radians): the distance to the nearest
        boundary on the left plus that on the right, each at most `reach`."""
        across = reach * np.array([-np.sin(heading), np.cos(heading)])
        here = Point(point)
        width = 0.0
        for side in (across, -across):
            hit = self._boundary.intersection(LineString([point, np.asarray(point) + side]))
            width += reach if hit.is_empty else float(here.distance(hit))
        return width

    def check_position(self, point: Sequence[float], name: str) -> np.ndarray:
        """The point as an array, or a GeometryError saying why the swimmer cannot be there."""
        xy = np.asarray(point, dtype=float)
        if xy.shape != (2,) or not np.all(np.isfinite(xy)):
            raise GeometryError(self.source, f"{name} must be two finite numbers, got {point!r}")
        where = Point(xy)
        label = f"{name} ({xy[0]:.4g}, {xy[1]:.4g})"
        if not self.domain_polygon.contains(where):
            raise GeometryError(self.source, f"{label} is outside the domain {_fmt(self.domain)}")
        for i, obstacle in enumerate(self.obstacles):
            if obstacle.covers(where):
                raise GeometryError(self.source, f"{label} is inside obstacle {i}")
        if self.cave is not None and not self.cave.contains(where):
            if Polygon(self.cave.exterior).contains(where):
                raise GeometryError(self.source, f"{label} is inside a pillar (a hole of the cave)")
            raise GeometryError(self.source, f"{label} is outside the cave")
        gap = self.wall_distance(xy)
        if gap < BELL_RADIUS:
            raise GeometryError(
                self.source, f"{label} is {gap:.4g} from a wall, closer than the bell radius {BELL_RADIUS:g}"
            )
        return xy


def _fmt(values: Iterable[float]) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in values) + ")"
