"""The mission file's schema: every key, its type, its default and its unit (docs/mission-reference.md
is generated from it).

Lengths are in the domain's units (the bell diameter d0 = 0.1), angles in degrees, times in periods T
(T = 2 s). Unknown keys are errors, so that a misspelt key is never silently ignored. Paths are
relative to the mission file.
"""

from __future__ import annotations

import copy
import math
import re
from typing import Annotated, Any, Literal, get_args

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    create_model,
    field_validator,
    model_validator,
)

from ..errors import did_you_mean
from ..planning.settings import PLANNER_KEYS, SENSING_KEYS, TEAM_KEYS
from ..scales import D0
from ..swimmer.stepping import PRESETS, RESOLUTIONS

# Strict scalars: YAML already types its values, so a quoted "1.6" or a `yes` where a number belongs is a
# mistake to report, not to coerce.
FiniteFloat = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Int = Annotated[int, Field(strict=True)]
Bool = Annotated[bool, Field(strict=True)]
Point = Annotated[tuple[FiniteFloat, FiniteFloat], Field(description="(x, y) in domain units")]
Bounds = tuple[FiniteFloat, FiniteFloat, FiniteFloat, FiniteFloat]
BoxSides = tuple[Annotated[FiniteFloat, Field(gt=0)], Annotated[FiniteFloat, Field(gt=0)]]


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class Solver(Section):
    box: Literal["auto"] | Annotated[FiniteFloat, Field(gt=0)] | BoxSides = Field(
        "auto", description="the periodic fluid box, domain units: 'auto', a side L (a square) or [Lx, Ly]; each side "
        "x resolution / d0 must be a whole count of cells of the form 2^a 3^b 5^c 7^d (at d0/16: 0.8, 1.2, 1.6, "
        "2.0, 3.2, ...). 'auto': for a closed cave, its bounding box plus a margin of a few cells and 0.5 d0, "
        "in the smallest such counts per axis; otherwise the smallest power-of-two square that holds the "
        "world's domain (the fluid box only: sensing and planning keep the world's domain)")

    @field_validator("box", mode="before")
    @classmethod
    def _box_form(cls, v):
        # one line for any wrong form, instead of one per member of the union
        if v is None or v == "auto":
            return "auto"
        sides = v if isinstance(v, (list, tuple)) else [v]
        if len(sides) != (2 if isinstance(v, (list, tuple)) else 1) or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in sides):
            raise ValueError(f"must be auto, a positive side L or [Lx, Ly], got {v!r}")
        return v

    resolution: Literal[RESOLUTIONS] = Field(  # type: ignore[valid-type]
        16, description="grid cells per bell diameter d0 (8, 16, 32 or 64); d0/16 is the working grid")
    reynolds: Annotated[FiniteFloat, Field(gt=0)] = Field(
        100.0, description="Reynolds number f d0^2 / nu, dimensionless (the paper: 10, 100, 1000)")
    stepping: Literal[tuple(PRESETS)] = Field(  # type: ignore[valid-type]
        "fast", description="time-stepping preset, no unit: 'fast' (missions, campaigns) or 'reference' "
        "(validation); the resolved coupling and dt are written to summary.json")
    contact: Annotated[FiniteFloat, Field(ge=0)] = Field(
        1.0, description="strength of the walls' short-range repulsion on the bell's markers within 3 cells "
        "of a rigid boundary, in units of the bell's largest marker force (0: off); without it a bell whose "
        "kernels overlap a wall's is held by the wall")
    threads: Annotated[Int, Field(ge=1)] = Field(
        1, description="FFTW threads of this run's fluid solve; inside a worker pool (evaluate, collect, "
        "finetune) a run always uses 1. More threads plan other transforms, so the bits differ from a "
        "1-thread run")
    fft_plan: Literal["measure", "estimate"] = Field(
        "measure", description="how FFTW picks its transforms, no unit: 'measure' times candidates on this "
        "machine (remembered in ~/.cache/jellymission); 'estimate' plans without timing, the same "
        "plan on every machine, so that a run can be repeated bit for bit elsewhere")


class SwimmerSpec(Section):
    start: Point | None = Field(
        None, description="start of the bell's mass centre, domain units; default: the cave file's start point")
    heading: FiniteFloat = Field(90.0, description="direction of the bell's axis at the start, degrees "
                                 "counter-clockwise from +x (90 points up)")
    sensor: Literal["lagrangian", "pressure_skin"] = Field(
        "pressure_skin", description="force sensor the controller reads, no unit: 'pressure_skin' (traction on the "
        "outer face, sees walls) or 'lagrangian' (the authors' sum of marker forces)")


class TeamMember(SwimmerSpec):
    start: Point = Field(description="start of this bell's mass centre, domain units (its home in an explore mission)")
    policy: Annotated[str, Field(strict=True, min_length=1)] | None = Field(
        None, description="this bell's controller, as the mission's policy key; default: the mission's policy")
    target: Point | None = Field(None, description="navigate: this bell's target, domain units; default: the "
                                 "mission's target, shared")


MAX_TEAM = 8


class Circle(Section):
    centre: Point = Field(description="centre, domain units")
    radius: Annotated[FiniteFloat, Field(gt=0)] = Field(description="radius, domain units")


class CircleObstacle(Section):
    circle: Circle = Field(description="a circular obstacle")


class PolygonObstacle(Section):
    polygon: list[Point] = Field(min_length=3, description="vertices (x, y) in domain units, closed implicitly")


class BoxObstacle(Section):
    box: Bounds = Field(description="[xmin, ymin, xmax, ymax] of a rectangular obstacle, domain units")

    @field_validator("box")
    @classmethod
    def _ordered(cls, v):
        if not (v[2] > v[0] and v[3] > v[1]):
            raise ValueError("needs xmax > xmin and ymax > ymin")
        return v


class RandomField(Section):
    count: Int = Field(ge=1, le=200, description="how many irregular obstacles to place (fewer if they do not fit)")
    radius: tuple[Annotated[FiniteFloat, Field(gt=0)], Annotated[FiniteFloat, Field(gt=0)]] = Field(
        (1.0 * D0, 2.5 * D0), description="[min, max] mean radius of each blob, domain units")
    min_gap: Annotated[FiniteFloat, Field(ge=0)] = Field(
        2.5 * D0, description="least distance between two obstacles, domain units; keep it above the "
        "narrowest passage the swimmer may use (2 d0)")
    clearance: Annotated[FiniteFloat, Field(ge=0)] = Field(
        2.0 * D0, description="least distance from the start and the target to any obstacle, domain units")
    region: Bounds | None = Field(None, description="[xmin, ymin, xmax, ymax] to place them in, domain units; "
                                  "default: the domain less 1 d0 at each side")
    seed: Int | None = Field(None, ge=0, description="seed of the field, no unit; default: the mission's seed")

    @model_validator(mode="after")
    def _radii(self):
        if self.radius[1] < self.radius[0]:
            raise ValueError("radius: max must not be below min")
        return self


class RandomObstacle(Section):
    random: RandomField = Field(description="a seeded field of random irregular obstacles (the paper's figure 11)")


def _obstacle_kind(value: Any) -> str | None:
    if isinstance(value, dict):
        kinds = [k for k in ("circle", "polygon", "box", "random") if k in value]
        return kinds[0] if len(kinds) == 1 else None
    if isinstance(value, BaseModel):
        return next(iter(type(value).model_fields))
    return None


Obstacle = Annotated[
    Annotated[CircleObstacle, Tag("circle")] | Annotated[PolygonObstacle, Tag("polygon")] | Annotated[BoxObstacle, Tag("box")] | Annotated[RandomObstacle, Tag("random")],
    Discriminator(_obstacle_kind, custom_error_type="obstacle_kind",
                  custom_error_message="an obstacle is a mapping with exactly one of the keys circle, polygon, "
                  "box, random"),
]


class RandomCaveSpec(Section):
    seed: Int = Field(ge=0, le=2**32 - 1, description="seed of the cave (geometry.caves.random_cave), no unit")
    size: Annotated[FiniteFloat, Field(gt=0, le=20)] = Field(
        2.4, description="side of the square domain the cave is drawn in, domain units (the world's domain)")
    corridors: Int = Field(6, ge=1, le=30, description="how many straight corridors, no unit")
    loop: Bool = Field(False, description="close one loop between two corridors' ends, where one fits")


class WorldSpec(Section):
    domain: Bounds | None = Field(
        None, description="[xmin, ymin, xmax, ymax] the swimmer's map covers, domain units; default: the cave "
        "file's bbox (or its shapes' bounds plus 4 d0), else [0, 0, box, box]")
    cave: Annotated[str, Field(strict=True)] | None = Field(None, description="GeoJSON or WKT file of the cave (and optionally obstacles, walls, "
                             "start, target by properties.role), a path relative to the mission file")
    random_cave: RandomCaveSpec | None = Field(
        None, description="a seeded random cave instead of a cave file: corridors 2.5-3.2 d0 wide, the start "
        "at its first node (swimmer.start may be left out), the domain [0, 0, size, size]")
    obstacles: list[Obstacle] = Field([], description="closed obstacles: circle, polygon, box or random")
    walls: list[Annotated[list[Point], Field(min_length=2)]] = Field(
        [], description="walls as polylines [[x, y], ...] in domain units")

    @field_validator("domain")
    @classmethod
    def _ordered(cls, v):
        if v is not None and not (v[2] > v[0] and v[3] > v[1]):
            raise ValueError("needs xmax > xmin and ymax > ymin")
        return v

    @model_validator(mode="after")
    def _one_cave(self):
        if self.cave is not None and self.random_cave is not None:
            raise ValueError("random_cave: give either a cave file or a random cave, not both")
        return self

    @field_validator("cave")
    @classmethod
    def _path(cls, v):
        if v is not None and not v.strip():
            raise ValueError("an empty path; leave the key out for a world without a cave")
        return v


def _section(name: str, doc: str, keys: dict[str, type[BaseModel]]) -> type[Section]:
    """A mission section whose keys are declared once, in the models that use them (default, bounds,
    description and unit); the file's values are checked strictly, as everywhere in the schema."""
    strict = {float: FiniteFloat, int: Int, float | None: FiniteFloat | None}
    fields = {key: (strict.get(model.model_fields[key].annotation, model.model_fields[key].annotation),
                    copy.deepcopy(model.model_fields[key]))
              for key, model in keys.items()}
    return create_model(name, __base__=Section, __doc__=doc, **fields)


SensingSpec = _section("SensingSpec", "What the swimmer sees of the boundary.", SENSING_KEYS)
TeamSpec = _section("TeamSpec", "How a team of bells shares its map, splits the frontiers and ends.", TEAM_KEYS)
PlannerSpec = _section("PlannerSpec", "Maze, A*, pilot and frontier settings.", PLANNER_KEYS)


class Limits(Section):
    periods: Annotated[FiniteFloat, Field(gt=0, le=10_000)] = Field(
        60.0, description="the run stops after this many periods T if the mission has not ended")
    contact_ends: Bool = Field(
        False, description="the run ends when the bell comes within 2 cells of a boundary (status contact) or "
        "within 1 d0 of the fluid box's edge (status box), as campaign episodes end; false: it swims on through "
        "contact")


class Output(Section):
    record: Bool = Field(True, description="write recording.rrd (rerun)")
    vorticity_every: Int = Field(4, ge=1, le=10_000, description="decisions (T/4 each) between vorticity "
                                 "images in the recording")
    checkpoint_every: Annotated[FiniteFloat, Field(gt=0, le=10_000)] = Field(
        5.0, description="periods T between checkpoints (what --resume continues from)")
    map: Bool = Field(True, description="write map.png, the final map with the trajectory")


class MissionSpec(Section):
    name: Annotated[str, Field(strict=True)] = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$",
                      description="mission name, no unit: letters, digits, '_', '.', '-'; the default output folder")
    kind: Literal["navigate", "explore"] = Field(
        description="'navigate' to the target, or 'explore' the cave until its whole boundary is seen, then home")
    seed: Int = Field(0, ge=0, le=2**32 - 1, description="seed of everything random in the mission, no unit")
    dynamics: Literal["fluid", "kinematic"] = Field(
        "fluid", description="'fluid': the bell in the immersed-boundary solver; 'kinematic': a planning preview "
        "without any fluid (a point that swims at the bell's measured speed for the channel it is in and turns at a "
        "bounded rate, docs/planning.md#kinematic-preview)")
    solver: Solver = Field(Solver(), description="the fluid: box, grid, Reynolds number, time stepping")
    swimmer: SwimmerSpec = Field(SwimmerSpec(), description="start, heading and force sensor of the one bell")
    swimmers: list[TeamMember] | None = Field(
        None, min_length=1, max_length=MAX_TEAM, description="a team of bells in one fluid instead of `swimmer`: "
        "start, heading, sensor and optionally policy and target of each; they pool what they see and split "
        "the frontiers between them")
    team: TeamSpec = Field(TeamSpec(), description="a team's map sharing, frontier split and end")  # type: ignore[valid-type]
    world: WorldSpec = Field(WorldSpec(), description="domain, cave, obstacles and walls")
    target: Point | None = Field(None, description="where a navigate mission goes, domain units; default: the "
                                 "cave file's target point")
    sensing: SensingSpec = Field(SensingSpec(), description="what the swimmer sees of the boundary")  # type: ignore[valid-type]
    planner: PlannerSpec = Field(PlannerSpec(), description="maze, A*, pilot and frontier settings")  # type: ignore[valid-type]
    policy: Annotated[str, Field(strict=True)] = Field("mpc", min_length=1, description="the controller, no unit: 'mpc' (the "
                        "default: the heading rule improved by rollout through the learned period map, along the "
                        "planned path pulled taut), 'heading' (the rule alone, the transparent baseline), a "
                        "shipped learned policy's name, or a path to a .pt file (a policy or a period map)")
    limits: Limits = Field(Limits(), description="when the run gives up")
    output: Output = Field(Output(), description="what the run writes")

    @model_validator(mode="after")
    def _target_for_kind(self):
        if self.kind == "explore" and (self.target is not None or any(b.target is not None for b in self.swimmers or ())):
            raise ValueError("target: an explore mission has no target (it explores, then swims home); "
                             "use kind: navigate")
        if self.swimmers is not None and "swimmer" in self.model_fields_set:
            raise ValueError("swimmers: give swimmer (one bell) or swimmers (a team), not both")
        return self

    @property
    def bells(self) -> list[SwimmerSpec]:
        """Every bell's spec: the team's, or the one swimmer as a team of one."""
        return list(self.swimmers) if self.swimmers is not None else [self.swimmer]

    def policy_of(self, k: int) -> str:
        bell = self.bells[k]
        return getattr(bell, "policy", None) or self.policy


def json_schema() -> dict:
    schema = MissionSpec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "jellymission mission file"
    return schema


def _models(annotation) -> list[type[BaseModel]]:
    """The models an annotation may hold (through Optional, unions, lists, tuples and Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in get_args(annotation) for m in _models(arg)]


def keys_at(loc, model: type[BaseModel] | None = None) -> list[str]:
    """The keys a mapping at `loc` (a pydantic error's path, less its last key) may hold."""
    models = [model or MissionSpec]
    for part in loc:
        if isinstance(part, int):
            continue
        inner = [m for model in models if part in model.model_fields for m in _models(model.model_fields[part].annotation)]
        if inner:  # else a union's tag (obstacles.0.circle.circle): the models stay
            models = inner
    return sorted({k for model in models for k in model.model_fields})


def error_lines(error: ValidationError, model: type[BaseModel] | None = None) -> list[str]:
    """One 'field.path: message' line per problem (`model`: the one validated, default MissionSpec)."""
    lines = []
    for e in error.errors(include_url=False):
        loc = [str(p) for p in e["loc"] if not (isinstance(p, str) and p in ("circle", "polygon", "box", "random")
                                                 and e["type"] == "obstacle_kind")]
        # a tagged union puts the tag into the path (obstacles.0.circle.circle.radius); keep one
        loc = [p for i, p in enumerate(loc) if not (i > 0 and p == loc[i - 1])]
        message = e["msg"]
        if e["type"] == "extra_forbidden":
            known = keys_at(e["loc"][:-1], model)
            hint = did_you_mean(e["loc"][-1], known, cutoff=0.75)  # keys are short: 'start' is not 'target'
            message = "unknown key" + (hint or f" (the keys here: {', '.join(known)})")
        elif e["type"] == "literal_error":
            expected = e.get("ctx", {}).get("expected", "")
            choices = re.findall(r"'([^']*)'", expected) or re.split(r", | or ", expected)
            message = (f"must be one of {', '.join(choices)}, got {e['input']!r}"
                       f"{did_you_mean(e['input'], choices)}")
        elif e["type"] == "missing" and e["loc"] and isinstance(e["loc"][-1], int):
            loc, message = loc[:-1], "too few values (a point is [x, y], bounds are [xmin, ymin, xmax, ymax])"
        elif e["type"] == "missing":
            message = "required key is missing"
        elif message.startswith("Value error, "):
            message = message[len("Value error, "):]
        for key in ("target", "swimmers"):  # a mission-wide check that is about one key
            if message.startswith(f"{key}: ") and not loc:
                loc, message = [key], message[len(f"{key}: "):]
        path = ".".join(loc) if loc else "mission"
        lines.append(f"{path}: {' '.join(message.split())}")
    return lines
