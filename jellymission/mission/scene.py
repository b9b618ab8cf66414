"""From a validated mission to what a run needs: the World, start, heading and target, the fluid box
that holds the world, the rigid markers of every boundary, and the planner's configuration.

Everything the file can get wrong beyond its types is checked here, before anything is written:
the cave file, shapes leaving the domain, a start inside an obstacle, a target outside the domain,
a box that cannot hold the world. Each problem is a ConfigError whose message names the field.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from shapely.geometry import LineString

from solvers.grid import fft_friendly, next_fft_friendly

from ..errors import ConfigError, GeometryError, MissionError
from ..geometry import World, circle, random_cave, random_obstacles
from ..geometry import box as box_shape
from ..geometry.shapes import as_polygon
from ..planning.settings import NavigationConfig, TeamConfig
from ..scales import D0
from ..swimmer.flow import FlowParameters
from ..swimmer.shape import body_frame_points, place
from .schema import BoxObstacle, CircleObstacle, MissionSpec, PolygonObstacle

CONTACT_CELLS = 3.0  # solvers.contact.CELLS: validate does not load the solver
DEFAULT_BOX = 1.6  # the 16 d0 box of the wall study, for worlds that give neither a domain nor a cave
MAX_GRID = 2048  # 2048^2 cells: about 1 GB of fields, and some ten minutes a period on 2 cores
MAX_MAZE_CELLS = 1000  # per side: the planner's grid graph grows as its square


@dataclass(frozen=True)
class Scene:
    spec: MissionSpec
    base_dir: Path
    cave_path: Path | None
    world: World  # world coordinates, with the first bell's start and target
    starts: np.ndarray  # (n, 2): every bell's start (its home)
    headings: np.ndarray  # (n,) radians, counter-clockwise from +x
    targets: list  # every bell's target (None for explore)
    navigation: NavigationConfig
    flow: FlowParameters | None  # None for dynamics: kinematic
    origin: np.ndarray  # the world point at the fluid box's (0, 0)
    markers: np.ndarray  # (n, 2) rigid markers in the box's frame, at h/2 (empty without boundaries or fluid)
    box_rule: str | None = None  # how the fluid box was chosen, for the run's provenance
    team: TeamConfig = TeamConfig()  # how a team shares its map, splits the frontiers and ends

    # the first bell's (a team of one's only one)
    @property
    def start(self) -> np.ndarray:
        return self.starts[0]

    @property
    def heading(self) -> float:
        return float(self.headings[0])

    @property
    def target(self) -> np.ndarray | None:
        return self.targets[0]

    @property
    def box(self) -> float | tuple[float, float] | None:
        """The fluid box: a side (square) or (Lx, Ly)."""
        return None if self.flow is None else self.flow.box


def _fail(field: str, problem: str) -> ConfigError:
    return ConfigError(f"{field}: {' '.join(problem.split())}")


@contextmanager
def _field(name: str):
    """Geometry problems inside the block are the mission's problem with field `name`."""
    try:
        yield
    except GeometryError as e:
        raise _fail(name, e.problem) from None


def build(spec: MissionSpec, base_dir: Path, cave_shape=None) -> Scene:
    """`cave_shape` (a Shapely polygon or a list of points) stands in for a cave file, for missions built in Python."""
    base_dir = Path(base_dir)
    drawn, cave_path = _drawn(spec, base_dir, cave_shape)
    if spec.kind == "explore" and drawn.cave is None:
        raise _fail("world.cave", "an explore mission needs a cave (world.cave, world.random_cave, or a cave shape "
                    "given in Python): it explores until the cave's whole boundary is seen; for open water use "
                    "kind: navigate with a target")
    domain = spec.world.domain or drawn.domain
    if domain is None:
        box = spec.solver.box
        sides = (DEFAULT_BOX, DEFAULT_BOX) if box == "auto" else (box, box) if np.isscalar(box) else box
        domain = (0.0, 0.0, *sides)
    domain = tuple(float(v) for v in domain)

    team = spec.swimmers is not None
    where = [f"swimmers.{k}" if team else "swimmer" for k in range(len(spec.bells))]
    starts = [np.asarray(b.start, dtype=float) if b.start is not None else drawn.start for b in spec.bells]
    if starts[0] is None:
        raise _fail("swimmer.start", "required key is missing (the world has no start point)")
    start = starts[0]
    targets = [None] * len(starts)
    if spec.kind == "navigate":
        shared = np.asarray(spec.target, dtype=float) if spec.target is not None else drawn.target
        targets = [np.asarray(b.target, dtype=float) if getattr(b, "target", None) is not None else shared
                   for b in spec.bells]
        missing = [k for k, t in enumerate(targets) if t is None]
        if missing:
            raise _fail(f"{where[missing[0]]}.target" if team else "target", "a navigate mission needs a target "
                        "(here, the mission's target shared by the team, or a target point in the cave file)"
                        if team else "a navigate mission needs a target (here, or a target point in the cave file)")
    target = targets[0]

    obstacles = list(drawn.obstacles)
    for i, item in enumerate(spec.world.obstacles):
        with _field(f"world.obstacles.{i}"):
            obstacles.extend(_obstacle(item, f"world.obstacles.{i}", spec, domain, start, target))
    walls = list(drawn.walls)
    for i, line in enumerate(spec.world.walls):
        if np.hypot(*np.diff(np.asarray(line, float), axis=0).T).sum() <= 0:
            raise _fail(f"world.walls.{i}", "a wall of zero length")
        walls.append(LineString(line))

    with _field("world"):
        shapes = World(domain, drawn.cave, obstacles, walls, source="world")
    for k, name in enumerate(where):
        with _field(f"{name}.start"):
            starts[k] = shapes.check_position(starts[k], "start")
        if targets[k] is not None:
            with _field(f"{name}.target" if team and spec.bells[k].target is not None else "target"):
                targets[k] = shapes.check_position(targets[k], "target")
    start, target = starts[0], targets[0]
    with _field("world"):
        world = World(domain, drawn.cave, obstacles, walls, start=start, target=target, source="world")

    navigation = _navigation(spec, domain)
    headings = np.radians([b.heading for b in spec.bells])
    if team:
        _check_team(np.array(starts), headings, spec.solver.resolution, where)
    origin = np.array(domain[:2], dtype=float)
    flow, markers, rule = None, np.zeros((0, 2)), None
    if spec.dynamics == "fluid":
        flow, origin, rule = _flow(spec, domain, world)
        markers = _markers(world, flow, origin)
        for k, name in enumerate(where):
            _check_bell(starts[k], headings[k], flow, origin, markers, f"{name}.start")
    return Scene(spec, base_dir, cave_path, world, np.array(starts), headings, targets, navigation, flow, origin,
                 markers, rule, TeamConfig(**spec.team.model_dump()))


@dataclass
class _Drawn:
    """What a cave file (or shape) brings: the cave, obstacles, walls, start, target and domain."""

    cave: object = None
    obstacles: list = field(default_factory=list)
    walls: list = field(default_factory=list)
    start: np.ndarray | None = None
    target: np.ndarray | None = None
    domain: tuple | None = None


def _drawn(spec: MissionSpec, base_dir: Path, cave_shape) -> tuple[_Drawn, Path | None]:
    w = spec.world
    if cave_shape is not None:
        if w.cave is not None or w.random_cave is not None:
            raise _fail("world.cave", "give the cave either as a file or as a shape, not both")
        with _field("world.cave"):
            cave = as_polygon(cave_shape, "cave")
        domain = None
        if w.domain is None:
            xmin, ymin, xmax, ymax = cave.bounds
            domain = (xmin - 4 * D0, ymin - 4 * D0, xmax + 4 * D0, ymax + 4 * D0)
        return _Drawn(cave=cave, domain=domain), None
    if w.random_cave is not None:
        r = w.random_cave
        drawn = random_cave(r.seed, size=r.size, corridors=r.corridors, loop=r.loop)
        return _Drawn(cave=drawn.polygon, start=np.array(drawn.start), domain=drawn.domain), None
    if w.cave is None:
        return _Drawn(), None
    cave_path = (base_dir / w.cave).resolve()
    if not cave_path.is_file():
        relative = "" if Path(w.cave).is_absolute() else f" ({w.cave} is relative to the mission file's folder, {base_dir.resolve()})"
        raise _fail("world.cave", f"file not found: {cave_path}{relative}")
    try:
        drawn = World.from_file(cave_path, domain=w.domain)
    except GeometryError as e:
        raise _fail("world.cave", str(e)) from None
    return _Drawn(drawn.cave, list(drawn.obstacles), list(drawn.walls), drawn.start, drawn.target,
                  drawn.domain), cave_path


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


# The tight box of a closed cave: its boundary's bounding box plus, on every side,
#   KERNEL_CELLS cells: the 4-point delta reaches 2h, so a wall and its periodic image across the box
#     edge (2 x 3h apart) never spread into or read from one node; and
#   WALL_MARGIN of rock outside the wall, which the wall's boundary layer and the pressure it holds
#     lean on. Measured with tools/box_margin.py (a1102b0): the fork cave (missions/caves/fork.geojson, d0/16,
#     fast), the bell swimming A0 for 1 T from the cave's start, against the 3.2 box (512^2) on the
#     same lattice. Margin 0 / 0.25 / 0.5 / 1 d0 (grids 350x450, 360x480, 375x480, 384x486): the bell's
#     centre within 1.8e-6 / 3.3e-7 / 2.0e-7 / 1.5e-7 d0 and its heading within 6e-6 degrees for all,
#     but the quarter-averaged skin force (the controller's sensor) off by 0.94 / 0.48 / 0.37 / 0.26 %.
#     0.5 d0 keeps the sensor within 0.4% for 14% more cells than none; past it the gain is slow.
KERNEL_CELLS = 3
WALL_MARGIN = 0.5 * D0


def _tight_region(world: World) -> tuple[float, float, float, float] | None:
    """Bounds of every boundary, for a closed cave: the swimmer lives inside the cave polygon, so no
    open water outside it can be reached (World.check_position refuses a start outside the cave).
    None for open worlds (no cave: obstacles, walls, open water), which keep the domain."""
    if world.cave is None:
        return None
    lines = world.boundary_lines
    lo = np.min([line.bounds[:2] for line in lines], axis=0)
    hi = np.max([line.bounds[2:] for line in lines], axis=0)
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def _sides(box) -> tuple[float, float]:
    return (float(box), float(box)) if np.isscalar(box) else (float(box[0]), float(box[1]))


def _flow(spec: MissionSpec, domain, world: World) -> tuple[FlowParameters, np.ndarray, str]:
    """The fluid box, the world point at its (0, 0) and the rule that chose it.

    A side that holds the domain's extent on its axis starts at the domain's edge (every box before
    tight boxes did); a shorter one, which only a closed cave allows, is centred on the cave. 'auto'
    picks the sides and then places them by the same rule, so the resolved mission (which writes
    the chosen sides) reruns in the very same box."""
    s = spec.solver
    h = D0 / s.resolution
    extent = (domain[2] - domain[0], domain[3] - domain[1])
    tight = _tight_region(world)
    if s.box == "auto" and tight is None:
        n = 8
        while n * D0 / s.resolution < max(extent) - 1e-9:
            n *= 2
        box = n * D0 / s.resolution
        rule = "auto: the smallest power-of-two square that holds the world's domain (an open world)"
    elif s.box == "auto":
        margin = KERNEL_CELLS + WALL_MARGIN / h
        counts = [max(8, next_fft_friendly(int(np.ceil((tight[k + 2] - tight[k]) / h + 2 * margin - 1e-6))))
                  for k in (0, 1)]
        box = counts[0] * D0 / s.resolution
        if counts[1] != counts[0]:
            box = (box, counts[1] * D0 / s.resolution)
        rule = (f"auto: the closed cave's bounds {_fmt(tight)} plus {KERNEL_CELLS} cells and {WALL_MARGIN / D0:g} d0 "
                f"a side, in the smallest 2^a 3^b 5^c 7^d counts")
    else:
        box = s.box if np.isscalar(s.box) else tuple(s.box)
        for side in _sides(box):
            cells = grid_size(side, s.resolution)
            n = int(round(cells))
            if abs(cells - n) > 1e-6 * cells or n < 8 or not fft_friendly(n):
                options = ", ".join(f"{k * D0 / s.resolution:g}" for k in (128, 160, 192, 240, 256))
                raise _fail("solver.box", f"{side:g} gives {cells:.4g} cells at d0/{s.resolution}; the FFT solver needs "
                            f"a whole count 2^a 3^b 5^c 7^d of at least 8 (for example {options})")
        rule = "given"
    sides = _sides(box)
    counts = [int(round(grid_size(side, s.resolution))) for side in sides]
    if max(counts) > MAX_GRID:
        raise _fail("solver", f"a {counts[0]} x {counts[1]} grid (box {_fmt(sides)} at d0/{s.resolution}) is beyond "
                    f"this solver's limit {MAX_GRID} a side; use a coarser resolution or a smaller world")
    origin = np.array(domain[:2], dtype=float)
    for k in (0, 1):
        if sides[k] >= extent[k] - 1e-9:
            continue
        if tight is not None and sides[k] >= tight[k + 2] - tight[k] + 2 * KERNEL_CELLS * h - 1e-9:
            # centred on the cave, but on the lattice a box at the domain's edge would have: the
            # bell and the walls then sit where they sit in cells in the full box. Off the lattice a
            # straight swim turned 0.76 degrees in one period (the kernels' translation error) and
            # the margin's own effect, a thousand times smaller, could not be seen
            shift = round((0.5 * (tight[k] + tight[k + 2] - sides[k]) - domain[k]) / h)
            origin[k] = domain[k] + shift * h
            if tight[k] - origin[k] >= 2 * h and origin[k] + sides[k] - tight[k + 2] >= 2 * h:
                continue
        what = (f"the closed cave's bounds {_fmt(tight)} with {KERNEL_CELLS} cells a side" if tight is not None
                else f"the world's domain {_fmt(domain)}")
        raise _fail("solver.box", f"{_fmt(sides) if not np.isscalar(box) else f'{box:g}'} cannot hold {what}; "
                    f"leave solver.box out (auto) to size the box to the world")
    flow = FlowParameters(reynolds=s.reynolds, resolution=s.resolution, box=box, stepping=s.stepping,
                          contact=s.contact)
    return flow, origin, rule


def _markers(world: World, flow: FlowParameters, origin: np.ndarray) -> np.ndarray:
    """Every boundary at h/2 in the box's frame. The box is periodic, so a wall running to the domain's
    edge wraps onto the opposite side: its end markers are folded in and their duplicates dropped."""
    if not world.boundary_lines:
        return np.zeros((0, 2))
    h = flow.grid().h
    sides = np.array(flow.lengths)
    points = np.mod(world.boundary_points(h / 2) - origin, sides)
    points = np.where(points >= sides, 0.0, points)  # mod can round a tiny negative up to the box side itself
    _, keep = np.unique(np.round(points / (1e-9 * sides)), axis=0, return_index=True)
    return np.ascontiguousarray(points[np.sort(keep)])


def _check_team(starts: np.ndarray, headings: np.ndarray, resolution: int, where: list[str]) -> None:
    """Every two bells of a team apart by more than the contact distance (3 cells: the two kernels'
    overlap, 2 cells, and the repulsion's reach beyond it), one line per pair that is not."""
    h = D0 / resolution
    reach = CONTACT_CELLS * h
    bells = [place(body_frame_points(h), s, a) for s, a in zip(starts, headings)]
    problems = []
    for j in range(len(bells)):
        for i in range(j):
            gap = float(np.sqrt(np.min(np.sum((bells[j][:, None, :] - bells[i][None, :, :]) ** 2, axis=2))))
            if gap <= reach:
                # mass centres closer than a bell's width: the two bells cross each other
                crossed = np.hypot(*(starts[j] - starts[i])) < D0
                what = "overlaps" if crossed else f"comes within {gap / D0:.3g} d0 of"
                problems.append(f"{where[j]}.start: the bell at {_fmt(starts[j])} {what} bell {i}'s at {_fmt(starts[i])}, "
                                f"closer than the contact distance 3h = {reach / D0:.3g} d0; move it away")
    if problems:
        raise MissionError(problems)


def _check_bell(start, heading, flow: FlowParameters, origin, markers, name: str = "swimmer.start") -> None:
    grid = flow.grid()
    points = place(body_frame_points(grid.h), start - origin, heading)  # the bell's markers, as the run places them
    lx, ly = flow.lengths
    if points.min() < 0 or points[:, 0].max() >= lx or points[:, 1].max() >= ly:
        raise _fail(name, f"the bell at {_fmt(start)} reaches outside the fluid box "
                    f"[{origin[0]:g}, {origin[0] + lx:g}) x [{origin[1]:g}, {origin[1] + ly:g})")
    # the nearest boundary marker among those within 2h of the bell's bounding box (a tree would load scipy,
    # slower to import than validate takes): any marker outside it is farther than 2h from every bell marker
    reach = 2 * grid.h
    near = markers[np.all((markers >= points.min(axis=0) - reach) & (markers <= points.max(axis=0) + reach), axis=1)]
    if len(near):
        gap = float(np.sqrt(np.min(np.sum((near[:, None, :] - points[None, :, :]) ** 2, axis=2))))
        if gap <= reach:
            raise _fail(name, f"the bell at {_fmt(start)} comes within {gap / D0:.3g} d0 of a boundary, "
                        f"closer than the solver's kernel width 2h = {2 * grid.h / D0:.3g} d0; move it away")


def _fmt(values) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in values) + ")"
