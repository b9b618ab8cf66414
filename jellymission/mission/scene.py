"""From a validated mission to what a run needs: the World, start, heading and target, the fluid box
that holds the world, the rigid markers of every boundary, and the planner's configuration.

Everything the file can get wrong beyond its types is checked here, before anything is written:
the cave file, shapes leaving the domain, a start inside an obstacle, a target outside the domain,
a box that cannot hold the world. Each problem is a ConfigError whose message names the field.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from shapely.geometry import LineString

from ..errors import ConfigError, GeometryError
from ..geometry import World, circle, random_cave, random_obstacles
from ..geometry import box as box_shape
from ..geometry.shapes import as_polygon
from ..planning.navigator import NavigationConfig
from ..scales import D0
from ..swimmer.bell import Bell
from ..swimmer.swimmer import FlowParameters
from .schema import BoxObstacle, CircleObstacle, MissionSpec, PolygonObstacle

DEFAULT_BOX = 1.6  # the 16 d0 box of the wall study, for worlds that give neither a domain nor a cave
MAX_GRID = 2048  # 2048^2 cells: about 1 GB of fields, and some ten minutes a period on 2 cores
MAX_MAZE_CELLS = 1000  # per side: the planner's grid graph grows as its square


@dataclass(frozen=True)
class Scene:
    spec: MissionSpec
    base_dir: Path
    cave_path: Path | None
    world: World  # world coordinates, with start and target
    start: np.ndarray
    heading: float  # radians, counter-clockwise from +x
    target: np.ndarray | None
    navigation: NavigationConfig
    flow: FlowParameters | None  # None for dynamics: kinematic
    origin: np.ndarray  # the world point at the fluid box's (0, 0)
    markers: np.ndarray  # (n, 2) rigid markers in the box's frame, at h/2 (empty without boundaries or fluid)

    @property
    def box(self) -> float | None:
        return None if self.flow is None else self.flow.box


def _fail(field: str, problem: str) -> ConfigError:
    return ConfigError(f"{field}: {' '.join(problem.split())}")


def _geometry(field: str, error: GeometryError) -> ConfigError:
    return _fail(field, error.problem)


def build(spec: MissionSpec, base_dir: Path, cave_shape=None) -> Scene:
    """`cave_shape` (a Shapely polygon or a list of points) stands in for a cave file, for missions built in Python."""
    base_dir = Path(base_dir)
    w = spec.world
    cave = cave_path = None
    file_obstacles, file_walls, file_start, file_target, file_domain = [], [], None, None, None
    if cave_shape is not None:
        if w.cave is not None or w.random_cave is not None:
            raise _fail("world.cave", "give the cave either as a file or as a shape, not both")
        try:
            cave = as_polygon(cave_shape, "cave")
        except GeometryError as e:
            raise _geometry("world.cave", e) from None
        if w.domain is None:
            xmin, ymin, xmax, ymax = cave.bounds
            file_domain = (xmin - 4 * D0, ymin - 4 * D0, xmax + 4 * D0, ymax + 4 * D0)
    elif w.cave is not None:
        cave_path = (base_dir / w.cave).resolve()
        if not cave_path.is_file():
            raise _fail("world.cave", f"file not found: {cave_path}")
        try:
            drawn = World.from_file(cave_path, domain=w.domain)
        except GeometryError as e:
            raise _fail("world.cave", str(e)) from None
        cave, file_obstacles, file_walls = drawn.cave, list(drawn.obstacles), list(drawn.walls)
        file_start, file_target, file_domain = drawn.start, drawn.target, drawn.domain
    elif w.random_cave is not None:
        r = w.random_cave
        drawn = random_cave(r.seed, size=r.size, corridors=r.corridors, loop=r.loop)
        cave, file_start, file_domain = drawn.polygon, np.array(drawn.start), drawn.domain

    domain = w.domain or file_domain
    if domain is None:
        side = spec.solver.box if spec.solver.box is not None else DEFAULT_BOX
        domain = (0.0, 0.0, side, side)
    domain = tuple(float(v) for v in domain)

    start = np.asarray(spec.swimmer.start, dtype=float) if spec.swimmer.start is not None else file_start
    if start is None:
        raise _fail("swimmer.start", "required key is missing (the world has no start point)")
    target = None
    if spec.kind == "navigate":
        target = np.asarray(spec.target, dtype=float) if spec.target is not None else file_target
        if target is None:
            raise _fail("target", "a navigate mission needs a target (here, or a target point in the cave file)")

    obstacles = list(file_obstacles)
    for i, item in enumerate(w.obstacles):
        field = f"world.obstacles.{i}"
        try:
            obstacles.extend(_obstacle(item, field, spec, domain, start, target))
        except GeometryError as e:
            raise _geometry(field, e) from None
    walls = list(file_walls)
    for i, line in enumerate(w.walls):
        if np.hypot(*np.diff(np.asarray(line, float), axis=0).T).sum() <= 0:
            raise _fail(f"world.walls.{i}", "a wall of zero length")
        walls.append(LineString(line))

    try:
        shapes = World(domain, cave, obstacles, walls, source="world")
    except GeometryError as e:
        raise _geometry("world", e) from None
    try:
        start = shapes.check_position(start, "start")
    except GeometryError as e:
        raise _geometry("swimmer.start", e) from None
    if target is not None:
        try:
            target = shapes.check_position(target, "target")
        except GeometryError as e:
            raise _geometry("target", e) from None
    try:
        world = World(domain, cave, obstacles, walls, start=start, target=target, source="world")
    except GeometryError as e:
        raise _geometry("world", e) from None

    navigation = _navigation(spec, domain)
    heading = float(np.radians(spec.swimmer.heading))
    origin = np.array(domain[:2], dtype=float)
    flow, markers = None, np.zeros((0, 2))
    if spec.dynamics == "fluid":
        flow = _flow(spec, domain)
        markers = _markers(world, flow, origin)
        _check_bell(start, heading, flow, origin, markers)
    return Scene(spec, base_dir, cave_path, world, start, heading, target, navigation, flow, origin, markers)


def _obstacle(item, field: str, spec: MissionSpec, domain, start, target) -> list:
    if isinstance(item, CircleObstacle):
        return [circle(item.circle.centre, item.circle.radius)]
    if isinstance(item, PolygonObstacle):
        return [as_polygon(list(item.polygon), field)]
    if isinstance(item, BoxObstacle):
        return [box_shape(*item.box)]
    field_spec = item.random
    region = field_spec.region or (domain[0] + D0, domain[1] + D0, domain[2] - D0, domain[3] - D0)
    seed = spec.seed if field_spec.seed is None else field_spec.seed
    keep = [p for p in (start, target) if p is not None]
    placed = random_obstacles(seed, region, field_spec.count, tuple(field_spec.radius), field_spec.min_gap, keep,
                              field_spec.clearance)
    if not placed:
        raise _fail(f"{field}.random", "no obstacle fits the region with these radii, gap and clearance")
    return placed


def _navigation(spec: MissionSpec, domain) -> NavigationConfig:
    p = spec.planner
    cells = max(domain[2] - domain[0], domain[3] - domain[1]) / p.cell
    if cells > MAX_MAZE_CELLS:
        raise _fail("planner.cell", f"{p.cell:g} makes a maze of {cells:.0f} cells per side (limit {MAX_MAZE_CELLS})")
    if spec.sensing.marker_spacing > p.cell:
        raise _fail("sensing.marker_spacing", f"{spec.sensing.marker_spacing:g} is wider than a maze cell "
                    f"({p.cell:g}): walls would cross cells without blocking them")
    return NavigationConfig.from_keys(p.model_dump(), spec.sensing.model_dump())


def grid_size(box: float, resolution: int) -> float:
    return box * resolution / D0


def _flow(spec: MissionSpec, domain) -> FlowParameters:
    s = spec.solver
    extent = max(domain[2] - domain[0], domain[3] - domain[1])
    if s.box is None:
        n = 8
        while n * D0 / s.resolution < extent - 1e-9:
            n *= 2
        box = n * D0 / s.resolution
    else:
        box = s.box
        cells = grid_size(box, s.resolution)
        n = int(round(cells))
        if abs(cells - n) > 1e-6 * cells or n < 8 or n & (n - 1):
            options = ", ".join(f"{k * D0 / s.resolution:g}" for k in (128, 256, 512))
            raise _fail("solver.box", f"{box:g} gives {cells:.4g} cells at d0/{s.resolution}; the FFT solver needs "
                        f"a power of two (for example {options})")
        if extent > box + 1e-9:
            raise _fail("solver.box", f"{box:g} cannot hold the world's domain {_fmt(domain)}, "
                        f"{extent:g} across; leave solver.box out to size the box to the world")
    if n > MAX_GRID:
        raise _fail("solver", f"a {n}^2 grid (box {box:g} at d0/{s.resolution}) is beyond this solver's limit "
                    f"{MAX_GRID}^2; use a coarser resolution or a smaller world")
    return FlowParameters(reynolds=s.reynolds, resolution=s.resolution, box=box, stepping=s.stepping)


def _markers(world: World, flow: FlowParameters, origin: np.ndarray) -> np.ndarray:
    """Every boundary at h/2 in the box's frame. The box is periodic, so a wall running to the domain's
    edge wraps onto the opposite side: its end markers are folded in and their duplicates dropped."""
    if not world.boundary_lines:
        return np.zeros((0, 2))
    h = flow.grid().h
    points = np.mod(world.boundary_points(h / 2) - origin, flow.box)
    points[points >= flow.box] = 0.0  # mod can round a tiny negative up to the box side itself
    _, keep = np.unique(np.round(points / (1e-9 * flow.box)), axis=0, return_index=True)
    return np.ascontiguousarray(points[np.sort(keep)])


def _check_bell(start, heading, flow: FlowParameters, origin, markers) -> None:
    grid = flow.grid()
    bell = Bell(grid.h, start - origin, heading)
    points = bell.points
    if points.min() < 0 or points.max() >= flow.box:
        raise _fail("swimmer.start", f"the bell at {_fmt(start)} reaches outside the fluid box "
                    f"[{origin[0]:g}, {origin[0] + flow.box:g}) x [{origin[1]:g}, {origin[1] + flow.box:g})")
    if len(markers):
        from scipy.spatial import cKDTree

        gap = float(cKDTree(markers).query(points)[0].min())
        if gap <= 2 * grid.h:
            raise _fail("swimmer.start", f"the bell at {_fmt(start)} comes within {gap / D0:.3g} d0 of a boundary, "
                        f"closer than the solver's kernel width 2h = {2 * grid.h / D0:.3g} d0; move it away")


def _fmt(values) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in values) + ")"
