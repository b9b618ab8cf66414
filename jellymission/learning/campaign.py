"""A data campaign: its YAML file, the seeded layout and random actions of each episode, and running it.

Episode i of a campaign with seed s draws everything from numpy's default_rng([s, i]), so its rows
depend on neither the number of workers nor the order in which episodes finish.

How actions are drawn. With the pull stroke the muscle loads are zero in quarters 2 and 3, and
regulation forces the action of quarters 1 and 3, so only the choice at quarter 0 changes the
swimmer. An episode therefore draws one action at each period's quarter 0 only when its hold
has run out (hold lengths uniform in `actions.hold_periods`, whole periods) and asks for that same
action in all four quarters of the period: no randomness is spent where it cannot matter, and a
turn held for several periods reaches the large heading rates the controller must know about.

Steered periods (`actions.steered`, default 0: all random). Random holds seldom swim far in a
straight line or come out of a turn the way a good controller does, and offline learning can only
rank actions in states the data visits. With `steered: f`, each period is, with probability f, one
of the `heading` rule's (planning.heading) steering to a goal drawn per episode
(`actions.goal_d0` from the start, in any direction); the other periods keep the random plan.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path
from typing import Annotated, Callable, Literal

import numpy as np
import shapely
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from shapely.geometry import LineString, Point
from shapely.geometry import box as shapely_box

from ..controllers import Controller, HeadingController
from ..episode import Episode, bell_in
from ..errors import ConfigError, GeometryError
from ..geometry import World, circle, markers
from ..geometry.sensing import NearMarkers, SensingConfig
from ..mission import schema
from ..runs import flow_provenance, run_jobs
from ..scales import D0
from ..swimmer.swimmer import FlowParameters

Kind = Literal["open", "wall", "cylinder", "corner", "corridor"]
KINDS = ("open", "wall", "cylinder", "corner", "corridor")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class CampaignSolver(schema.Solver):
    """The fluid of a campaign: a mission's solver keys, with the box its layouts are drawn in, and a time
    step that may override the preset's."""

    box: Annotated[float, Field(gt=0)] = Field(1.6, description="side of the periodic fluid box, domain units")
    dt: Annotated[float, Field(gt=0)] | None = Field(
        None, description="time step overriding the preset's (time units); none: the preset's")
    # off, unlike a mission's: a campaign's episode ends at contact (2 cells), and its datasets were
    # collected without the repulsion
    contact: Annotated[float, Field(ge=0)] = Field(
        0.0, description="strength of the walls' short-range repulsion (as a mission's solver.contact); 0: off")

    def flow(self) -> FlowParameters:
        return FlowParameters(reynolds=self.reynolds, resolution=self.resolution, box=self.box, stepping=self.stepping,
                              dt=self.dt, contact=self.contact)


def _range(lo_min: float = 0.0):
    def check(v: tuple[float, float]) -> tuple[float, float]:
        if not (lo_min <= v[0] <= v[1]):
            raise ValueError(f"must be [low, high] with {lo_min:g} <= low <= high")
        return v
    return check


class Start(_Strict):
    margin_d0: float = Field(4.0, gt=0, description="starts lie at least this far from the box edge")


class Wall(_Strict):
    distance_d0: tuple[float, float] = (0.75, 3.0)
    length_d0: float = Field(14.0, gt=0, description="the wall is a straight plate this long, clipped to the box")

    @model_validator(mode="after")
    def _ok(self):
        _range(0.0)(self.distance_d0)
        return self


class Cylinder(_Strict):
    radius_d0: tuple[float, float] = (0.5, 2.0)
    ahead_d0: tuple[float, float] = (1.5, 5.0)
    lateral_d0: tuple[float, float] = (-2.0, 2.0)
    clearance_d0: float = Field(0.75, gt=0, description="least gap from the start centre to the cylinder's surface")

    @model_validator(mode="after")
    def _ok(self):
        _range(0.0)(self.radius_d0)
        _range(0.0)(self.ahead_d0)
        _range(-1e9)(self.lateral_d0)
        return self


class Corner(_Strict):
    """Two straight arms from one apex: where a cave's corridor bends. Most starts lie outside the angle,
    beside the convex corner a bell rounds, the rest inside it."""

    angle_deg: tuple[float, float] = (60.0, 120.0)
    distance_d0: tuple[float, float] = (0.75, 2.5)
    apex_d0: tuple[float, float] = Field((0.5, 3.0), description="the apex lies this far from the start, any way")
    arm_d0: float = Field(7.0, gt=0, description="length of each arm, clipped to the box")

    @model_validator(mode="after")
    def _ok(self):
        for v in (self.angle_deg, self.distance_d0, self.apex_d0):
            _range(0.0)(v)
        if self.angle_deg[1] >= 180:
            raise ValueError("angle_deg: the arms' angle must be below 180 degrees")
        return self


class Corridor(_Strict):
    """Two parallel walls with the bell between them, and in a share of episodes a wall across one end: a
    cave's corridor and its dead end."""

    width_d0: tuple[float, float] = (2.2, 3.2)
    clearance_d0: float = Field(0.75, gt=0, description="least distance from the start to either side wall")
    closed: float = Field(0.5, ge=0, le=1, description="share of corridors with a wall across one end")
    end_d0: tuple[float, float] = Field((1.5, 5.0), description="from the start to the end wall, along the corridor")
    length_d0: float = Field(14.0, gt=0, description="length of the side walls, clipped to the box")

    @model_validator(mode="after")
    def _ok(self):
        _range(0.0)(self.width_d0)
        _range(0.0)(self.end_d0)
        if self.width_d0[0] <= 2 * self.clearance_d0:
            raise ValueError("width_d0: the narrowest corridor must leave the start clearance_d0 from both walls")
        return self


class Actions(_Strict):
    weights: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    hold_periods: tuple[int, int] = (1, 3)
    steered: float = Field(0.0, ge=0, le=1, description="fraction of periods the heading rule chooses")
    goal_d0: tuple[float, float] = (4.0, 10.0)

    @model_validator(mode="after")
    def _ok(self):
        _range(0.0)(self.goal_d0)
        if min(self.weights) < 0 or sum(self.weights) <= 0:
            raise ValueError("weights: must be non-negative with a positive sum")
        if not 1 <= self.hold_periods[0] <= self.hold_periods[1]:
            raise ValueError("hold_periods: must be [low, high] with 1 <= low <= high")
        return self


class Campaign(_Strict):
    """A campaign file (missions/campaigns/*.yaml)."""

    name: str
    seed: int = Field(ge=0)
    episodes: int = Field(gt=0)
    decisions: int = Field(gt=0, description="decisions per episode, at most (an episode ends early at contact or the box edge)")
    solver: CampaignSolver = CampaignSolver()
    # episode i has kind cycle[i % len(cycle)], the cycle holding each kind `mix[kind]` times
    mix: dict[Kind, int] = {"open": 1, "wall": 1, "cylinder": 1}
    start: Start = Start()
    wall: Wall = Wall()
    cylinder: Cylinder = Cylinder()
    corner: Corner = Corner()
    corridor: Corridor = Corridor()
    actions: Actions = Actions()

    @model_validator(mode="after")
    def _ok(self):
        if any(v < 0 for v in self.mix.values()) or sum(self.mix.values()) == 0:
            raise ValueError("mix: counts must be non-negative with a positive sum")
        return self

    def kind(self, index: int) -> Kind:
        cycle = [k for k in KINDS for _ in range(self.mix.get(k, 0))]
        return cycle[index % len(cycle)]

    def identity(self, resolved: tuple[str, float] | None = None) -> str:
        """A hash of everything that shapes an episode: the episode count is left out, so a campaign
        can grow (resume with more episodes) without invalidating what is done. `resolved` (coupling, dt)
        stands in for what the stepping preset resolves to now: the identity a dataset collected under an
        earlier preset recorded."""
        fields = self.model_dump(mode="json", exclude={"episodes"})
        if self.actions.steered == 0:  # fields added later, at their defaults, keep older datasets' identity
            for key in ("steered", "goal_d0"):
                fields["actions"].pop(key)
        if self.solver.contact == 0:
            fields["solver"].pop("contact")
        for kind in ("corner", "corridor"):  # sections added later: a campaign that draws none keeps its identity
            if not self.mix.get(kind):
                fields.pop(kind)
        for key, default in (("threads", 1), ("fft_plan", "measure")):
            if fields["solver"].get(key) == default:
                fields["solver"].pop(key)
        # the preset's resolved step too: a preset whose dt changes must not grow an old dataset
        flow = self.solver.flow()
        fields["resolved_stepping"] = list(resolved or (flow.coupling_scheme, flow.step))
        return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:16]


def load(path: str | Path) -> tuple[Campaign, str]:
    """The validated campaign and its text; a bad file is one ConfigError naming the field."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must be a mapping of campaign fields")
    try:
        campaign = Campaign.model_validate(data)
        campaign.solver.flow()
    except ValidationError as e:
        err = e.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "campaign"
        raise ConfigError(f"{path}: {where}: {err['msg']}") from None
    return campaign, text


def nearest_boundary(world: dict) -> NearMarkers:
    """For an episode's world description: its boundary as a controller reads it. Called with points (n, 2),
    their nearest points on its walls or cylinder, exactly (NaN rows in open water); sectors() as a mission
    gives them, from markers spaced along the boundary as a sensor's are."""
    if world["kind"] == "wall":
        line = LineString(world["wall"])
    elif world["kind"] in ("corner", "corridor"):
        line = shapely.MultiLineString(world["walls"])
    elif world["kind"] == "cylinder":
        line = Point(world["cylinder"]["centre"]).buffer(world["cylinder"]["radius"], quad_segs=64).exterior
    else:
        return NearMarkers(np.zeros((0, 2)))
    return _Boundary(line)


class _Boundary(NearMarkers):
    def __init__(self, line):
        super().__init__(markers.sample(list(getattr(line, "geoms", [line])), SensingConfig().marker_spacing).points)
        self.line = line

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        points = shapely.points(np.asarray(xy, dtype=float))
        return shapely.get_coordinates(shapely.line_interpolate_point(self.line, shapely.line_locate_point(self.line, points)))


def episode_world(campaign: Campaign, index: int, rng: np.random.Generator) -> tuple[World, np.ndarray, float, dict]:
    """The episode's world, start and heading (radians), and a JSON-able description of its world."""
    flow = campaign.solver.flow()
    lx, ly = flow.lengths
    margin = campaign.start.margin_d0 * D0
    if margin >= min(lx, ly) / 2:
        raise ConfigError(f"start.margin_d0: {campaign.start.margin_d0:g} d0 leaves no room in a {lx:g} x {ly:g} box")
    kind = campaign.kind(index)
    domain = (0.0, 0.0, lx, ly)
    inner = shapely_box(2 * flow.grid().h, 2 * flow.grid().h, lx - 2 * flow.grid().h, ly - 2 * flow.grid().h)
    for _ in range(1000):  # rejection sampling; the draws come from the episode's own generator
        start = rng.uniform((margin, margin), (lx - margin, ly - margin), 2)
        heading = float(rng.uniform(-np.pi, np.pi))
        description: dict = {"kind": kind}
        try:
            if kind == "open":
                world = World(domain=domain, source=f"episode {index}")
            elif kind == "wall":
                dw = rng.uniform(*campaign.wall.distance_d0) * D0
                normal_angle = rng.uniform(-np.pi, np.pi)
                normal = np.array([np.cos(normal_angle), np.sin(normal_angle)])
                foot = start + dw * normal
                along = np.array([-normal[1], normal[0]]) * campaign.wall.length_d0 * D0 / 2
                line = LineString([foot - along, foot + along]).intersection(inner)
                if line.is_empty or not isinstance(line, LineString) or line.length < 4 * D0:
                    continue
                world = World(domain=domain, walls=[line], source=f"episode {index}")
                description.update(wall=[list(c) for c in line.coords], distance_d0=dw / D0,
                                   normal_deg=float(np.degrees(normal_angle)))
            elif kind in ("corner", "corridor"):
                lines = (_corner if kind == "corner" else _corridor)(campaign, start, rng, inner)
                if lines is None:
                    continue
                world = World(domain=domain, walls=lines, source=f"episode {index}")
                description.update(walls=[[list(c) for c in line.coords] for line in lines])
            else:
                c = campaign.cylinder
                radius = rng.uniform(*c.radius_d0) * D0
                ahead, lateral = rng.uniform(*c.ahead_d0) * D0, rng.uniform(*c.lateral_d0) * D0
                axis = np.array([np.cos(heading), np.sin(heading)])
                centre = start + ahead * axis + lateral * np.array([-axis[1], axis[0]])
                if np.hypot(*(centre - start)) - radius < c.clearance_d0 * D0:
                    continue
                if not inner.contains(Point(centre).buffer(radius)):
                    continue
                world = World(domain=domain, obstacles=[circle(centre, radius)], source=f"episode {index}")
                description.update(cylinder={"centre": centre.tolist(), "radius": radius})
            world.check_position(start, "start")
            bell_in(world, start, heading, flow)  # refuses a bell within the kernel width of a rigid: draw again
        except (GeometryError, ConfigError):
            continue
        description.update(start=start.tolist(), heading_deg=float(np.degrees(heading)))
        return world, start, heading, description
    raise ConfigError(f"episode {index}: no valid {kind} layout in 1000 draws; widen the campaign's ranges")


def _corner(campaign: Campaign, start: np.ndarray, rng: np.random.Generator, inner) -> list[LineString] | None:
    """A corner's bent wall near `start`, or None where the draw misses the corner's ranges."""
    c = campaign.corner
    where = rng.uniform(-np.pi, np.pi)
    apex = start + rng.uniform(*c.apex_d0) * D0 * np.array([np.cos(where), np.sin(where)])
    first = rng.uniform(-np.pi, np.pi)
    second = first + np.radians(rng.uniform(*c.angle_deg))
    arm = c.arm_d0 * D0
    bent = LineString([apex + arm * np.array([np.cos(first), np.sin(first)]), apex,
                       apex + arm * np.array([np.cos(second), np.sin(second)])]).intersection(inner)
    if not isinstance(bent, LineString) or len(bent.coords) != 3:  # an arm clipped away
        return None
    low, high = c.distance_d0
    return [bent] if low * D0 <= bent.distance(Point(start)) <= high * D0 else None


def _corridor(campaign: Campaign, start: np.ndarray, rng: np.random.Generator, inner) -> list[LineString] | None:
    """A corridor's walls round `start`, closed at one end in a share of draws; None where clipped apart."""
    c = campaign.corridor
    width = rng.uniform(*c.width_d0) * D0
    angle = rng.uniform(-np.pi, np.pi)
    along = np.array([np.cos(angle), np.sin(angle)])
    across = np.array([-along[1], along[0]])
    play = width / 2 - c.clearance_d0 * D0
    middle = start + rng.uniform(-play, play) * across  # the point of the corridor's axis beside the start
    half = c.length_d0 * D0 / 2
    if rng.random() < c.closed:
        end = middle + rng.uniform(*c.end_d0) * D0 * along
        far = end - 2 * half * along
        lines = [LineString([far + width / 2 * across, end + width / 2 * across, end - width / 2 * across,
                             far - width / 2 * across])]
    else:
        lines = [LineString([middle - half * along + s * width / 2 * across, middle + half * along + s * width / 2 * across])
                 for s in (1, -1)]
    clipped = [line.intersection(inner) for line in lines]
    if any(not isinstance(line, LineString) or line.length < 4 * D0 for line in clipped):
        return None
    return clipped


def action_plan(campaign: Campaign, rng: np.random.Generator) -> np.ndarray:
    """The chosen action of every decision: one draw per hold, held for whole periods (module docstring)."""
    a = campaign.actions
    p = np.asarray(a.weights, float) / sum(a.weights)
    periods = -(-campaign.decisions // 4)
    plan = []
    while len(plan) < periods:
        action = int(rng.choice(4, p=p))
        plan += [action] * int(rng.integers(a.hold_periods[0], a.hold_periods[1] + 1))
    return np.repeat(plan[:periods], 4)[:campaign.decisions]


class Plan(Controller):
    """The campaign's actions as a controller: the drawn plan, decision by decision, and in steered periods
    the heading rule's choice at quarter 0, held for the period, steering to the episode's goal."""

    name = "campaign"

    def __init__(self, plan: np.ndarray, steered: np.ndarray | None = None):
        self.plan, self.steered = plan, steered
        self.rule = HeadingController() if steered is not None else None
        self.reset()

    def reset(self) -> None:
        self.k, self.held = 0, None

    def act(self, rows: np.ndarray, target: np.ndarray, path=None, clearance=None) -> int:
        k, action = self.k, int(self.plan[self.k])
        self.k += 1
        if self.rule is not None and self.steered[k // 4]:
            if k % 4 == 0:  # the rule decides at quarter 0 and its choice is held for the period
                self.held = self.rule.act(rows, target)
            action = self.held
        return int(action)

    def state(self) -> dict[str, np.ndarray]:
        return {"k": np.array(self.k), "held": np.array(-1 if self.held is None else self.held)}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        self.k, held = int(state["k"]), int(state["held"])
        self.held = None if held < 0 else held


def run_episode(job: tuple[dict, int]) -> dict:
    """One episode from (campaign fields, index): raw rows from record_now() on, and what made them."""
    fields, index = job
    campaign = Campaign.model_validate(fields)
    rng = np.random.default_rng([campaign.seed, index])
    world, start, heading, description = episode_world(campaign, index, rng)
    plan = action_plan(campaign, rng)
    flow = campaign.solver.flow()
    body, watch = bell_in(world, start, heading, flow)
    goal = steered = None
    if campaign.actions.steered > 0:  # drawn after the plan, so steered: 0 leaves every draw as it was
        angle = rng.uniform(-np.pi, np.pi)
        goal = start + rng.uniform(*campaign.actions.goal_d0) * D0 * np.array([np.cos(angle), np.sin(angle)])
        steered = rng.random(len(plan) // 4 + 1) < campaign.actions.steered
        description["goal"] = goal.tolist()
    episode = Episode(body, Plan(plan, steered), target=goal, watch=watch, periods=len(plan) / 4)
    started = time.perf_counter()
    end = episode.start().run()
    log = episode.log
    return {"index": index, "identity": campaign.identity(), "rows": np.array(log.rows),
            "world": description, "end": end, "min_gap": min(log.gaps), "seconds": time.perf_counter() - started}


def collect(path: str | Path, out: str | Path, workers: int | None = None, cluster: str | None = None,
            resume: bool = False, progress: Callable[[int, int, int], None] | None = None) -> Path:
    """Run the campaign in `path` into the HDF5 dataset `out`: every finished episode goes at once, whole,
    into its own part file beside it (OUT.parts/), and the parts are assembled into `out` at the end."""
    from ..rundir import check_out, hold

    campaign, text = load(path)
    out = check_out(Path(out), kind="file")
    with hold(out.parent, f"jellymission collect {path}", lock=Path(f"{out}.lock")):
        _collect(campaign, text, out, workers, cluster, resume, progress)
    return out


def _collect(campaign: Campaign, text: str, out: Path, workers, cluster, resume: bool, progress) -> None:
    from . import dataset

    parts = dataset.parts_dir(out)
    if (out.exists() or parts.exists()) and not resume:
        raise ConfigError(f"out: {out} (or its parts) exists; pass --resume to continue it")
    parts.mkdir(parents=True, exist_ok=True)
    if out.exists():  # its episodes count as done even where their parts were deleted
        dataset.unpack(out, parts, campaign.identity())
    done = dataset.finished(parts, campaign.identity())
    todo = [i for i in range(campaign.episodes) if i not in done]
    decisions = sum(done.values())
    counts = {"episodes": len([i for i in done if i < campaign.episodes]), "decisions": decisions}
    if progress:
        progress(counts["episodes"], campaign.episodes, 0)

    def store(result: dict) -> None:
        dataset.write_part(parts, result)
        counts["episodes"] += 1
        if progress:
            progress(counts["episodes"], campaign.episodes, len(result["rows"]) - 1)

    fields = campaign.model_dump(mode="json")
    run_jobs(run_episode, [(fields, i) for i in todo], store, workers, cluster)
    attrs = {"campaign_yaml": text, "campaign_name": campaign.name, "campaign_identity": campaign.identity(),
             "seed": campaign.seed, "episodes": campaign.episodes, **_provenance(campaign.solver.flow())}
    dataset.assemble(parts, out, campaign.episodes, attrs)


def _provenance(flow: FlowParameters) -> dict:
    from dataclasses import asdict

    from ..files import versions
    from ..swimmer.bell import BellParameters
    from ..swimmer.swimmer import ROW_FIELDS

    p = flow_provenance(flow)
    bell = BellParameters()
    return {"stepping": p["stepping"], "coupling": p["coupling"], "dt": p["dt"], "grid": p["grid"], "h": p["h"],
            "box": flow.box, "resolution": flow.resolution, "reynolds": flow.reynolds,
            "bell": json.dumps(asdict(bell)), "stroke": bell.stroke, "regulation": True,
            "row_fields": json.dumps(list(ROW_FIELDS)),
            "versions": json.dumps(versions(("jellymission", "numpy", "scipy", "numba", "pyfftw", "h5py", "shapely")))}
