"""The generators of a suite's families: seed -> the mission keys that vary (start, heading, target,
world, box), each drawn from np.random.default_rng(seed) alone, so an instance depends on its seed and
its family's parameters only. Lengths are in domain units (d0 = 0.1), angles in degrees.

`scale` multiplies every generated length (positions, sizes, the box) about the origin, so that a family
fits a smaller box for tests; the cave families do not scale (their corridors are sized in d0).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..geometry import random_cave, random_obstacles
from ..scales import D0

Number = Annotated[float, Field(allow_inf_nan=False)]
Range = tuple[Number, Number]
IntRange = tuple[Annotated[int, Field(strict=True, ge=1)], Annotated[int, Field(strict=True, ge=1)]]


class Params(BaseModel):
    """A family's jitter: the ranges its instances are drawn from."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="after")
    def _ordered(self):
        for name, value in self:
            if isinstance(value, tuple) and len(value) == 2 and value[1] < value[0]:
                raise ValueError(f"{name}: max must not be below min")
        return self


class SingleObstacle(Params):
    """The paper's figure 8, no parameters: a cylinder between the start and the target, everything jittered."""


class ObstacleField(Params):
    count: IntRange = Field((5, 8), description="how many irregular blobs (fewer only where they do not fit)")
    radius: Range = Field((0.05, 0.1), description="mean radius of a blob, domain units")
    min_gap: float = Field(0.25, ge=0, description="least distance between two blobs, domain units")
    clearance: float = Field(0.25, ge=0, description="least distance from the start and the target to a blob")
    edge: float = Field(0.25, gt=0, description="start and target lie this far inside opposite edges of the box")
    heading_jitter: float = Field(30.0, ge=0, description="start heading: towards the target +- this, degrees")


class ExternalFlow(Params):
    """The paper's figure 11 as missions/external_flow.yaml draws it: a diagonal crossing of the box,
    some 15 d0, through a seeded field of unknown irregular blobs of that mission's sizes and count."""

    count: int = Field(8, ge=1, description="irregular blobs asked for, as the mission asks; fewer come back where "
                       "no more fit at min_gap (4 to 6 in the 1.6 box, as in the mission)")
    least: int = Field(4, ge=1, description="a field with fewer blobs than this is drawn again")
    radius: Range = Field((0.07, 0.13), description="mean radius of a blob, domain units")
    min_gap: float = Field(0.3, ge=0, description="least distance between two blobs, domain units")
    clearance: float = Field(0.3, ge=0, description="least distance from the start and the target to a blob")
    inset: Range = Field((0.2, 0.3), description="start and target lie this far (x and y) inside opposite "
                         "corners of the box, domain units")
    heading_jitter: float = Field(15.0, ge=0, description="start heading: towards the target +- this, degrees")


class Passage(Params):
    gap_d0: Range = Field((2.5, 4.0), description="width of the gap, d0")
    thickness: Range = Field((0.1, 0.15), description="thickness of the two obstacles, domain units")
    walls: float = Field(0.5, ge=0, le=1, description="probability that the gap is between two wall ends, not "
                         "between two obstacles")
    heading_jitter: float = Field(20.0, ge=0, description="start heading 90 +- this, degrees")


class AlongWall(Params):
    offset_d0: Range = Field((0.75, 1.5), description="distance of the start and the target (so of the straight "
                             "line between them) from the wall, d0")
    tilt: Range = Field((-20.0, 20.0), description="the wall's angle from the vertical, degrees")
    heading_jitter: float = Field(10.0, ge=0, description="start heading: along the wall +- this, degrees")


class OpenWater(Params):
    distance_d0: Range = Field((4.0, 8.0), description="distance from the start to the target, d0")
    sectors: int = Field(12, ge=1, le=360, description="the target's bearing from the start heading lies in "
                         "sector seed mod sectors of the full circle (behind included), uniform inside it")
    start_jitter: float = Field(0.2, ge=0, description="start: the box centre +- this in x and y, domain units")


class CaveNavigate(Params):
    corridors: IntRange = Field((5, 7), description="corridors of the random cave (geometry.caves.random_cave)")
    size: float = Field(2.4, gt=0, description="side of the cave's domain, domain units")


class Explore(Params):
    caves: dict[int, str] = Field({}, description="seed -> cave file (relative to the suite file) for the "
                                  "instances that explore a drawn cave; every other seed explores a random cave")
    corridors: IntRange = Field((5, 7), description="corridors of a random cave")
    loop: float = Field(0.5, ge=0, le=1, description="probability that a random cave has a loop")
    size: float = Field(2.4, gt=0, description="side of a random cave's domain, domain units")


def _pt(p, s: float = 1.0) -> list[float]:
    return [round(float(p[0]) * s, 6), round(float(p[1]) * s, 6)]


def single_obstacle(seed: int, p: SingleObstacle, s: float, base_dir: Path) -> dict:
    """In the 1.6 box: start (0.8 +- 0.1, 0.25), heading 90 +- 10 degrees, a cylinder of radius 1 to 1.5 d0
    centred at (0.8 +- 0.1, 0.72 +- 0.05), target (0.8 +- 0.15, 1.25), as missions/single_obstacle.yaml
    places them. The draws are those of the first evaluator's layouts, in the same order: seed for seed,
    the same instances as every single-obstacle result since the third training round."""
    rng = np.random.default_rng(seed)
    start = (float(0.8 + rng.uniform(-0.1, 0.1)), 0.25)
    heading = float(90.0 + rng.uniform(-10, 10))
    centre = (float(0.8 + rng.uniform(-0.1, 0.1)), float(0.72 + rng.uniform(-0.05, 0.05)))
    radius = float(rng.uniform(1.0, 1.5) * D0)
    target = (float(0.8 + rng.uniform(-0.15, 0.15)), 1.25)
    return {"kind": "navigate", "solver": {"box": 1.6 * s},
            "swimmer": {"start": [start[0] * s, start[1] * s], "heading": heading},
            "world": {"obstacles": [{"circle": {"centre": [centre[0] * s, centre[1] * s], "radius": radius * s}}]},
            "target": [target[0] * s, target[1] * s]}


def _side_point(side: int, along: float, edge: float, box: float) -> np.ndarray:
    """A point `edge` inside side 0 (bottom), 1 (right), 2 (top) or 3 (left), at `along` on it."""
    return np.array([(along, edge), (box - edge, along), (along, box - edge), (edge, along)][side])


def obstacle_field(seed: int, p: ObstacleField, s: float, base_dir: Path) -> dict:
    rng = np.random.default_rng(seed)
    box = 1.6
    side = int(rng.integers(4))
    start = _side_point(side, rng.uniform(0.3, box - 0.3), p.edge, box)
    target = _side_point((side + 2) % 4, rng.uniform(0.3, box - 0.3), p.edge, box)
    towards = np.degrees(np.arctan2(*(target - start)[::-1]))
    heading = towards + rng.uniform(-p.heading_jitter, p.heading_jitter)
    count = int(rng.integers(p.count[0], p.count[1] + 1))
    region = (0.15, 0.15, box - 0.15, box - 0.15)
    blobs = []
    for _ in range(20):  # a field that came out short of the least count is drawn again
        blobs = random_obstacles(rng, region, count, tuple(p.radius), p.min_gap, [start, target], p.clearance,
                                 attempts=4000)
        if len(blobs) >= p.count[0]:
            break
    return _crossing(blobs, box, start, heading, target, s)


def _crossing(blobs, box: float, start, heading: float, target, s: float) -> dict:
    """A navigate mission across a field of blobs: the box, the start and heading, the blobs, the target."""
    obstacles = [{"polygon": [_pt(v, s) for v in np.asarray(b.exterior.coords)[:-1]]} for b in blobs]
    return {"kind": "navigate", "solver": {"box": box * s},
            "swimmer": {"start": _pt(start, s), "heading": round(float(heading), 4)},
            "world": {"obstacles": obstacles}, "target": _pt(target, s)}


def external_flow(seed: int, p: ExternalFlow, s: float, base_dir: Path) -> dict:
    rng = np.random.default_rng(seed)
    box = 1.6
    corner = int(rng.integers(4))  # which diagonal, and which way along it
    near = np.array([rng.uniform(*p.inset), rng.uniform(*p.inset)])
    far = box - np.array([rng.uniform(*p.inset), rng.uniform(*p.inset)])
    flip = np.array([corner in (1, 2), corner in (2, 3)])  # mirror the crossing into the drawn corner
    start, target = np.where(flip, box - near, near), np.where(flip, box - far, far)
    towards = np.degrees(np.arctan2(*(target - start)[::-1]))
    heading = towards + rng.uniform(-p.heading_jitter, p.heading_jitter)
    blobs = []
    for _ in range(20):  # a field that came out short of the least count is drawn again
        blobs = random_obstacles(rng, (0.15, 0.15, box - 0.15, box - 0.15), p.count, tuple(p.radius), p.min_gap,
                                 [start, target], p.clearance)
        if len(blobs) >= p.least:
            break
    return _crossing(blobs, box, start, heading, target, s)


def passage(seed: int, p: Passage, s: float, base_dir: Path) -> dict:
    rng = np.random.default_rng(seed)
    box = 1.6
    y = rng.uniform(0.65, 0.85)
    x = rng.uniform(0.55, 1.05)
    width = rng.uniform(*p.gap_d0) * D0
    thick = rng.uniform(*p.thickness)
    left, right = x - width / 2, x + width / 2
    world: dict
    if rng.uniform() < p.walls:  # two wall ends, the walls running to the box's edges (periodic: they join)
        world = {"walls": [[_pt((0.0, y), s), _pt((left, y), s)], [_pt((right, y), s), _pt((box, y), s)]]}
    else:
        world = {"obstacles": [{"box": [0.0, (y - thick / 2) * s, left * s, (y + thick / 2) * s]},
                               {"box": [right * s, (y - thick / 2) * s, box * s, (y + thick / 2) * s]}]}
    start = (x + rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.3))
    heading = 90.0 + rng.uniform(-p.heading_jitter, p.heading_jitter)
    target = (x + rng.uniform(-0.35, 0.35), rng.uniform(1.2, 1.35))
    return {"kind": "navigate", "solver": {"box": box * s},
            "swimmer": {"start": _pt(start, s), "heading": round(float(heading), 4)}, "world": world,
            "target": _pt(target, s)}


def along_wall(seed: int, p: AlongWall, s: float, base_dir: Path) -> dict:
    rng = np.random.default_rng(seed)
    box = 1.6
    x = rng.uniform(0.6, 1.0)
    side = 1.0 if rng.uniform() < 0.5 else -1.0
    d_start, d_target = (rng.uniform(*p.offset_d0) * D0 for _ in range(2))
    tilt = rng.uniform(*p.tilt)
    c, sn = np.cos(np.radians(tilt)), np.sin(np.radians(tilt))
    centre = np.array([box / 2, box / 2])

    def turn(q):
        q = np.asarray(q, float) - centre
        return centre + np.array([c * q[0] - sn * q[1], sn * q[0] + c * q[1]])

    wall = [turn((x, 0.1)), turn((x, 1.5))]
    start, target = turn((x + side * d_start, 0.25)), turn((x + side * d_target, 1.3))
    heading = 90.0 + tilt + rng.uniform(-p.heading_jitter, p.heading_jitter)
    return {"kind": "navigate", "solver": {"box": box * s},
            "swimmer": {"start": _pt(start, s), "heading": round(float(heading), 4)},
            "world": {"walls": [[_pt(wall[0], s), _pt(wall[1], s)]]}, "target": _pt(target, s)}


def open_water(seed: int, p: OpenWater, s: float, base_dir: Path) -> dict:
    rng = np.random.default_rng(seed)
    box = 3.2
    start = np.array([box / 2, box / 2]) + rng.uniform(-p.start_jitter, p.start_jitter, 2)
    heading = rng.uniform(0.0, 360.0)
    width = 360.0 / p.sectors
    bearing = -180.0 + width * (seed % p.sectors) + rng.uniform(0.0, width)  # from the start heading, ccw
    distance = rng.uniform(*p.distance_d0) * D0
    angle = np.radians(heading + bearing)
    target = start + distance * np.array([np.cos(angle), np.sin(angle)])
    return {"kind": "navigate", "solver": {"box": box * s},
            "swimmer": {"start": _pt(start, s), "heading": round(float(heading), 4)}, "world": {},
            "target": _pt(target, s)}


def far_end(polygon, start, spacing: float = D0 / 4, inset: float = D0) -> tuple[float, float]:
    """The point of the cave farthest from `start` along the cave (geodesic, on a grid of `spacing`),
    at least `inset` from its walls."""
    return tuple(_geodesic(polygon, start, spacing, inset)[-1])


def _geodesic(polygon, start, spacing: float = D0 / 4, inset: float = D0) -> np.ndarray:
    """The shortest way inside the cave (on a grid of `spacing`, at least `inset` from its walls) from the
    grid point nearest `start` to the point farthest from it along the cave, as (n, 2) points."""
    import shapely
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    inner = polygon.buffer(-inset)
    xmin, ymin, xmax, ymax = inner.bounds
    xs, ys = np.arange(xmin, xmax, spacing), np.arange(ymin, ymax, spacing)
    gx, gy = np.meshgrid(xs, ys)
    inside = shapely.contains_xy(inner, gx, gy)
    index = -np.ones(inside.shape, int)
    index[inside] = np.arange(inside.sum())
    rows, cols, weights = [], [], []
    padded = np.pad(index, 1, constant_values=-1)
    height, width = index.shape
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):  # each neighbour pair once
        b = padded[1 + di:1 + di + height, 1 + dj:1 + dj + width]
        ok = (index >= 0) & (b >= 0)
        rows.append(index[ok])
        cols.append(b[ok])
        weights.append(np.full(int(ok.sum()), np.hypot(di, dj)))
    points = np.column_stack([gx[inside], gy[inside]])
    n = len(points)
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    source = int(np.argmin(np.sum((points - np.asarray(start)) ** 2, axis=1)))
    distance, before = dijkstra(graph, directed=False, indices=source, return_predecessors=True)
    distance[~np.isfinite(distance)] = -1
    way = [int(np.argmax(distance))]
    while way[-1] != source:
        way.append(int(before[way[-1]]))
    return points[way[::-1]]


def cave_navigate(seed: int, p: CaveNavigate, s: float, base_dir: Path) -> dict:
    rng = np.random.default_rng(seed)
    corridors = int(rng.integers(p.corridors[0], p.corridors[1] + 1))
    heading = rng.uniform(0.0, 360.0)
    cave = random_cave(seed, size=p.size, corridors=corridors)
    return {"kind": "navigate", "swimmer": {"heading": round(float(heading), 4)},
            "world": {"random_cave": {"seed": seed, "size": p.size, "corridors": corridors}},
            "target": _pt(far_end(cave.polygon, cave.start))}


EXPLORE_CAVES = 1_000_000  # explore's random cave of seed s is random_cave(EXPLORE_CAVES + s)


def explore(seed: int, p: Explore, s: float, base_dir: Path) -> dict:
    if seed in p.caves:
        return {"kind": "explore", "world": {"cave": p.caves[seed]}}
    rng = np.random.default_rng(seed)
    corridors = int(rng.integers(p.corridors[0], p.corridors[1] + 1))
    loop = bool(rng.uniform() < p.loop)
    heading = rng.uniform(0.0, 360.0)
    # its own cave seed, so that explore and cave_navigate do not draw the same caves from the same seeds
    return {"kind": "explore", "swimmer": {"heading": round(float(heading), 4)},
            "world": {"random_cave": {"seed": EXPLORE_CAVES + seed, "size": p.size, "corridors": corridors,
                                      "loop": loop}}}


class ExploreTeam(Explore):
    bells: int = Field(2, ge=1, le=8, description="bells in the team: the first as the explore family's instance "
                       "of the same seed (its start and heading), the others behind it along the cave")
    spacing_d0: float = Field(2.0, gt=1.2, description="centre distance between two bells in line, d0")


def explore_team(seed: int, p: ExploreTeam, s: float, base_dir: Path) -> dict:
    """The explore family's instance of this seed (the same cave, start and heading) with a team: the bells
    after the first stand in line ahead of it along the cave's longest way from the start, spacing_d0
    apart, each heading along the way."""
    from ..geometry import World

    single = explore(seed, p, s, base_dir)
    world = single["world"]
    if "cave" in world:
        drawn = World.from_file(base_dir / world["cave"])
        polygon, start = drawn.cave, np.asarray(drawn.start, float)
    else:
        r = world["random_cave"]
        cave = random_cave(r["seed"], size=r["size"], corridors=r["corridors"], loop=r["loop"])
        polygon, start = cave.polygon, np.asarray(cave.start, float)
    way = _geodesic(polygon, start)
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(way, axis=0).T))])
    heading = single.get("swimmer", {}).get("heading", 90.0)
    bells = [{"start": _pt(start), "heading": heading}]
    for k in range(1, p.bells):
        i = min(int(np.searchsorted(along, k * p.spacing_d0 * D0)), len(way) - 1)
        ahead = way[min(i + 2, len(way) - 1)] - way[max(i - 2, 0)]
        bells.append({"start": _pt(way[i]), "heading": round(float(np.degrees(np.arctan2(ahead[1], ahead[0]))), 4)})
    mission = {key: value for key, value in single.items() if key != "swimmer"}
    return {**mission, "swimmers": bells}


# generator name -> (its parameters, the function, whether it scales)
# a generator gets the seed, its parameters, the scale and the suite file's folder (for the files it reads)
GENERATORS: dict[str, tuple[type[Params], Callable[[int, Params, float, Path], dict], bool]] = {
    "single_obstacle": (SingleObstacle, single_obstacle, True),
    "obstacle_field": (ObstacleField, obstacle_field, True),
    "external_flow": (ExternalFlow, external_flow, True),
    "passage": (Passage, passage, True),
    "along_wall": (AlongWall, along_wall, True),
    "open_water": (OpenWater, open_water, True),
    "cave_navigate": (CaveNavigate, cave_navigate, False),
    "explore": (Explore, explore, False),
    "explore_team": (ExploreTeam, explore_team, False),
}
