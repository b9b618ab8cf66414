"""One episode of the swimmer: the loop that `run`, `evaluate`, `collect` and the Gymnasium env share.

The swimmer is a team of n >= 1 bells in one body (one fluid, or the kinematic preview), and every bell
decides each quarter. Each decision k (a quarter period, T/4) is one pass of `Episode.run`:

1. sense and plan: the navigator (a planning Team: one Navigator a bell, their maps pooled, the frontiers
   split between them) looks from every mass centre and plans one Decision a bell whose trip goes on
   (mode, pilot, goal, path, coverage); without a navigator the pilot is the episode's fixed target;
2. stop when the trip is over (every bell's navigator says arrived, home or unreachable; with
   team.finish 'any', the first bell home) or the period limit is reached;
3. control: each bell's controller picks its action from its rows and its decision; a bell whose trip
   is over drifts (`Episode.swim` takes the actions from outside instead: the Gymnasium env, a caller
   stepping by hand);
4. swim: the body advances one decision, giving row k + 1 and the shape of every bell;
5. record: the log appends what the outputs, the recording and a checkpoint need, and the watch ends
   the episode when a bell touches a boundary or nears the fluid box's edge (where it asks to), and
   always when a bell comes within the kernel width of the box's edge (`left_box`).

The log is one declared dataclass, a Track a bell: it saves and restores itself, so that an episode
resumed from a checkpoint (the body, the navigator, the controllers and the log) ends exactly as an
unbroken one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.spatial import cKDTree

from solvers import BlowUpError, LeftBoxError, RigidBoundary

from .bodies import FluidBody
from .controllers import Controller
from .errors import ConfigError
from .files import write_npz
from .geometry import World
from .geometry.markers import sample
from .planning.navigator import Decision, Navigator
from .planning.team import Team
from .scales import D0, PERIOD
from .swimmer.actions import Action
from .swimmer.state import COL
from .swimmer.swimmer import FlowParameters, Swimmer

# The bell must stay this far (in cells) from a rigid boundary: at 2h the two delta kernels touch and
# the rigid forcing starts holding the bell (the Swimmer refuses to start closer, for the same reason).
CONTACT_CELLS = 2.0
# ... and this far (in d0) from the edge of the periodic box, beyond which it would meet its own wake.
BOX_MARGIN_D0 = 1.0
_EPS = 1e-9
# how each field of the log is stored: stacked into one array, ragged (one array of variable length per
# decision), strings, or as it is
_STACK, _RAGGED, _STRINGS, _ARRAY, _SCALAR, _EVENTS = "stack", "ragged", "strings", "array", "scalar", "events"


def _kept(how: str, factory=list):
    return field(default_factory=factory, metadata={"how": how})


def _arrays(obj, prefix: str = "") -> dict[str, np.ndarray]:
    """The declared fields of a Track or Log as arrays, by how each is stored."""
    out = {}
    for f in fields(obj):
        value, how, name = getattr(obj, f.name), f.metadata.get("how"), prefix + f.name
        if how == _STACK:
            out[name] = np.array(value)
        elif how == _RAGGED:
            out[f"{name}.lengths"] = np.array([len(v) for v in value], dtype=np.int64)
            out[name] = np.concatenate(value) if value else np.zeros((0, 2))
        elif how == _STRINGS:
            out[name] = np.array(value, dtype=str)
        elif how == _EVENTS:
            out[f"{name}.at"] = np.array([e[0] for e in value], dtype=np.int64)
            out[f"{name}.text"] = np.array([e[1] for e in value], dtype=str)
        elif how is not None:
            out[name] = np.asarray(value)
    return out


def _values(cls, z: dict[str, np.ndarray], prefix: str = "") -> dict:
    values = {}
    for f in fields(cls):
        how, name = f.metadata.get("how"), prefix + f.name
        if how == _STACK:
            values[f.name] = list(z[name])
        elif how == _RAGGED:
            lengths = z[f"{name}.lengths"]
            values[f.name] = np.split(z[name], np.cumsum(lengths)[:-1]) if len(lengths) else []
        elif how == _STRINGS:
            values[f.name] = [str(v) for v in z[name]]
        elif how == _EVENTS:
            values[f.name] = [(int(a), str(b)) for a, b in zip(z[f"{name}.at"], z[f"{name}.text"])]
        elif how == _SCALAR:
            values[f.name] = float(z[name]) if z[name].dtype.kind == "f" else z[name].item()
        elif how is not None:
            values[f.name] = z[name]
    return values


@dataclass
class Track:
    """One bell's part of the log: one entry per state (rows, shapes, gaps) or per decision (the rest)."""

    rows: list[np.ndarray] = _kept(_STACK)  # ROW_FIELDS rows, world frame; row 0 the bell at rest
    shapes: list[np.ndarray] = _kept(_STACK)  # the bell's markers (the kinematic preview: its point)
    gaps: list[float] = _kept(_STACK)  # least distance from the bell to a boundary marker (with a watch)
    modes: list[str] = _kept(_STRINGS)  # the navigator's mode at each decision
    pilots: list[np.ndarray] = _kept(_STACK)  # (2,) each, NaN where the trip had ended
    goals: list[np.ndarray] = _kept(_STACK)
    coverages: list[float] = _kept(_STACK)  # the share of the boundary this bell's map holds
    paths: list[np.ndarray] = _kept(_RAGGED)  # the planned path at each decision
    status: str = field(default="", metadata={"how": _SCALAR})  # how the bell's trip ended ("" while it goes on)
    ended_at: int = field(default=-1, metadata={"how": _SCALAR})  # the decision at which it ended

    @property
    def position(self) -> np.ndarray:
        return self.rows[-1][[COL["centre_x"], COL["centre_y"]]]


@dataclass
class Log:
    """Everything an episode keeps: each bell's Track, and what the team shares (the map's history)."""

    tracks: list[Track] = field(default_factory=list)
    seen_at: np.ndarray = _kept(_ARRAY, lambda: np.zeros(0, np.int64))  # decision each sensor marker was first seen
    observed_at: np.ndarray = _kept(_ARRAY, lambda: np.zeros(0, np.int64))  # ... each maze cell first observed
    explored_at: float = field(default=np.nan, metadata={"how": _SCALAR})  # t/T the whole boundary was seen
    events: list[tuple[int, str]] = _kept(_EVENTS)
    wall_seconds: float = field(default=0.0, metadata={"how": _SCALAR})  # before the current segment
    spacing: list[float] = _kept(_STACK)  # a team's least distance between two bells' markers, each state

    @property
    def decisions(self) -> int:
        return len(self.tracks[0].rows) - 1

    def arrays(self) -> dict[str, np.ndarray]:
        out = _arrays(self)
        out["bells"] = np.array(len(self.tracks))
        for i, track in enumerate(self.tracks):
            out.update(_arrays(track, f"track{i}."))
        return out

    @classmethod
    def from_arrays(cls, z: dict[str, np.ndarray]) -> Log:
        tracks = [Track(**_values(Track, z, f"track{i}.")) for i in range(int(z["bells"]))]
        return cls(tracks=tracks, **_values(cls, z))


# A team of one's log reads as that bell's track: log.rows is tracks[0].rows, and so on
for _name in ("rows", "shapes", "gaps", "modes", "pilots", "goals", "coverages", "paths"):
    setattr(Log, _name, property(lambda self, name=_name: getattr(self.tracks[0], name)))


class Watch:
    """Why a bell cannot swim on: it touches a rigid boundary, or it nears the fluid box's edge.

    Distances are taken in the world's frame, between the bell's markers and the boundaries' rigid
    markers; the box spans [origin, origin + box]. With `ends` the episode ends at contact and within
    BOX_MARGIN_D0 of the box's edge (evaluations, campaigns, the Gymnasium env); whatever `ends` says
    it ends, as `left_box`, when a marker comes within the kernel width (2 cells) of the edge, where
    the periodic box would fold the bell's forcing onto the far side (missions too)."""

    def __init__(self, markers: np.ndarray, flow: FlowParameters, origin=(0.0, 0.0), ends: bool = True):
        self.tree = cKDTree(markers) if len(markers) else None
        self.contact = CONTACT_CELLS * flow.grid().h
        self.origin = np.asarray(origin, float)
        self.lengths = np.array(flow.lengths)  # (Lx, Ly)
        self.margin = BOX_MARGIN_D0 * D0
        self.edge = CONTACT_CELLS * flow.grid().h
        self.ends = ends  # False: measure gaps only (missions run on through contact, as they always have)

    def gap(self, shape: np.ndarray) -> float:
        """Closest distance from the bell to any rigid marker (inf in open water)."""
        return float(self.tree.query(shape)[0].min()) if self.tree is not None else float("inf")

    @staticmethod
    def spacing(shapes: list[np.ndarray]) -> float:
        """Least distance between the markers of two bells of a team (inf for a team of one)."""
        least = np.inf
        for i in range(len(shapes)):
            for j in range(i + 1, len(shapes)):
                d2 = np.sum((shapes[i][:, None, :] - shapes[j][None, :, :]) ** 2, axis=2)
                least = min(least, float(np.sqrt(d2.min())))
        return least

    def end(self, shape: np.ndarray, gap: float) -> str | None:
        inside = shape - self.origin
        if self.ends:
            if gap <= self.contact:
                return "contact"
            if inside.min() < self.margin or np.any(inside.max(axis=0) > self.lengths - self.margin):
                return "box"
        if inside.min() < self.edge or np.any(inside.max(axis=0) > self.lengths - self.edge):
            return "left_box"
        return None


def boundary_markers(world: World, flow: FlowParameters) -> list[RigidBoundary]:
    """The world's boundaries as IB rigid markers at h/2, one RigidBoundary per line (world frame = box frame)."""
    spacing = flow.grid().h / 2
    return [RigidBoundary(f"boundary{i}", sample([line], spacing).points) for i, line in enumerate(world.boundary_lines)]


def bell_in(world: World, start: np.ndarray, heading: float, flow: FlowParameters):
    """A Swimmer at `start` (heading in radians) among the world's rigid boundaries, in a box whose frame is
    the world's, and the watch that ends its episode. The world must fit in the box [0, Lx] x [0, Ly]."""
    xmin, ymin, xmax, ymax = world.domain
    lx, ly = flow.lengths
    if xmin < 0 or ymin < 0 or xmax > lx + 1e-12 or ymax > ly + 1e-12:
        raise ConfigError(f"world: domain {world.domain} does not fit in the solver box [0, {lx:g}] x [0, {ly:g}]")
    walls = boundary_markers(world, flow)
    body = FluidBody(Swimmer(start, heading, flow, rigids=walls))
    points = np.concatenate([w.points for w in walls]) if walls else np.zeros((0, 2))
    return body, Watch(points, flow)


class Episode:
    """A body (one bell or a team) swimming under its controllers: navigated (a planning Team plans every
    decision) or towards a fixed target (the pilot is the target), until the trip ends, the watch stops
    it, or the period limit."""

    def __init__(self, body, controller: Controller | list[Controller] | None = None, navigator: Team | None = None,
                 target=None, watch: Watch | None = None, periods: float = np.inf, finish: str = "all"):
        self.body, self.watch = body, watch
        self.n = body.n
        # one controller a bell: a team's bells may fly different policies, and each keeps its own state
        self.controllers = list(controller) if isinstance(controller, (list, tuple)) else [controller]
        if controller is None:
            self.controllers *= self.n
        if len(self.controllers) != self.n:
            raise ConfigError(f"episode: {len(self.controllers)} controllers for {self.n} bells")
        self.team = navigator  # a planning Team (one Navigator a bell), or None: the pilot is the target
        if self.team is not None and len(self.team.navigators) != self.n:
            raise ConfigError(f"episode: {len(self.team.navigators)} navigators for {self.n} bells")
        self.target = None if target is None else np.asarray(target, float)
        self.limit = periods * PERIOD
        if finish not in ("all", "any"):
            raise ConfigError(f"team.finish: must be all or any, got {finish!r}")
        self.finish = finish
        self.log = Log()
        self.status: str | None = None
        self.message: str | None = None

    @property
    def controller(self) -> Controller | None:
        """The first bell's controller (a team of one's only one)."""
        return self.controllers[0]

    @property
    def navigator(self) -> Navigator | None:
        """The first bell's navigator (a team of one's only one)."""
        return None if self.team is None else self.team.navigators[0]

    def start(self) -> Episode:
        """The log of a fresh episode: the bells at rest."""
        for c in {id(c): c for c in self.controllers if c is not None}.values():
            c.reset()
        shapes = self.body.shapes()
        self.log = Log(tracks=[Track(rows=[row], shapes=[shape]) for row, shape in zip(self.body.first_rows(), shapes)])
        if self.team is not None:
            self.log.seen_at = np.full(len(self.navigator.seen.seen), -1, dtype=np.int64)
            self.log.observed_at = np.full(self.navigator.maze.size, -1, dtype=np.int64)
        self._watch(shapes)
        return self

    # --- one decision -------------------------------------------------------------------------
    @property
    def going(self) -> list[bool]:
        """Per bell: whether its trip goes on."""
        return [not t.status for t in self.log.tracks]

    def sense(self) -> list[Decision | None]:
        """Step 1: every bell's decision at the current state (recorded); None for a bell whose trip is over."""
        log, k = self.log, self.log.decisions
        if self.team is None:
            decisions = [Decision("target", self.target, self.target, np.zeros((0, 2)), 0.0)] * self.n
        else:
            modes = [nav.mode for nav in self.team.navigators]
            decisions = self.team.decide([t.position for t in log.tracks], self.going)
            seen = self.team.seen_union()
            log.seen_at[(log.seen_at < 0) & seen] = k
            observed = np.logical_or.reduce([nav.maze.observed for nav in self.team.navigators])
            log.observed_at[(log.observed_at < 0) & observed] = k
            t = self.body.time / PERIOD
            if np.isnan(log.explored_at) and self.team.complete:
                log.explored_at = t
                log.events.append((k, f"whole boundary seen at {t:.2f} T"))
            for i, (decision, before) in enumerate(zip(decisions, modes)):
                if decision is not None and (decision.mode != before or k == 0):
                    who = "" if self.n == 1 else f"bell {i}: "
                    log.events.append((k, f"{who}{decision.mode} at {t:.2f} T"))
        nan2 = np.full(2, np.nan)
        for track, decision in zip(log.tracks, decisions):
            if decision is None:  # the trip is over: the bell drifts where it ended
                track.modes.append(track.status)
                track.pilots.append(nan2)
                track.goals.append(nan2)
                track.coverages.append(track.coverages[-1] if track.coverages else 0.0)
                track.paths.append(np.zeros((0, 2)))
                continue
            track.modes.append(decision.mode)
            track.pilots.append(nan2 if decision.pilot is None else np.asarray(decision.pilot, float))
            track.goals.append(nan2 if decision.goal is None else np.asarray(decision.goal, float))
            track.coverages.append(decision.coverage)
            track.paths.append(np.asarray(decision.path, float).reshape(-1, 2))
        return decisions

    def over(self, decisions: list[Decision | None]) -> str | None:
        """Step 2: why the episode ends before this decision, if it does. A bell whose navigator ended its
        trip is done; the team ends when every bell is (team.finish all) or the first one is home (any)."""
        k = self.log.decisions
        if self.team is not None:
            for track, decision, nav in zip(self.log.tracks, decisions, self.team.navigators):
                if decision is not None and decision.pilot is None:
                    arrived_home = decision.mode == "arrived" and nav.target is None
                    track.status, track.ended_at = ("home" if arrived_home else decision.mode), k
            statuses = [t.status for t in self.log.tracks]
            if all(statuses) or (self.finish == "any" and any(s in ("home", "arrived") for s in statuses)):
                failed = [s for s in statuses if s and s not in ("home", "arrived")]
                return failed[0] if failed else next(s for s in statuses if s)
        if self.body.time >= self.limit - _EPS:
            return "period_limit"
        return None

    def control(self, decisions: list[Decision | None]) -> list[int]:
        """Step 3: each bell's controller's action (-1 for the kinematic preview, which has no actions); a
        bell whose trip is over (or ends at this decision while others swim on) drifts."""
        if self.body.kind == "kinematic":
            return [-1] * self.n
        return [int(Action.DRIFT) if d is None or d.pilot is None or self._hovering(i, d) else c.steer(t.rows, d)
                for i, (c, t, d) in enumerate(zip(self.controllers, self.log.tracks, decisions))]

    def _hovering(self, i: int, decision: Decision) -> bool:
        """A bell of a team waiting at home while the others hold every frontier: its pilot is where it is,
        and a bell cannot swim on the spot, so it drifts (as a bell whose trip is over does)."""
        if self.team is None or not self.team.navigators[i].waiting or decision.pilot is None:
            return False
        gap = np.hypot(*(np.asarray(decision.pilot) - self.log.tracks[i].position))
        return gap <= self.team.navigators[i].config.goal_tolerance

    def swim(self, actions, decisions: list[Decision | None] | None = None) -> str | None:
        """Steps 4 and 5: one decision of the body, recorded; why the episode ends after it, if it does.
        `actions`: one a bell (an int for a team of one)."""
        actions = [int(actions)] if np.isscalar(actions) else [int(a) for a in actions]
        if decisions is None:
            pilots = [self.target] * self.n
        else:
            pilots = [None if d is None else d.pilot for d in decisions]
        try:
            rows = self.body.step(actions, pilots)
        except LeftBoxError as e:  # the solver stops a bell that crossed the edge within one decision
            self.message = str(e)
            return "left_box"
        except BlowUpError as e:
            self.message = str(e)
            return "blew_up"
        shapes = self.body.shapes()
        for track, row, shape in zip(self.log.tracks, rows, shapes):
            track.rows.append(row)
            track.shapes.append(shape)
        return self._watch(shapes)

    def _watch(self, shapes: list[np.ndarray]) -> str | None:
        if self.n > 1:
            self.log.spacing.append(Watch.spacing(shapes))
        if self.watch is None:
            return None
        ended = None
        for track, shape in zip(self.log.tracks, shapes):
            gap = self.watch.gap(shape)
            track.gaps.append(gap)
            ended = ended or self.watch.end(shape, gap)
        if ended is None and self.n > 1 and self.watch.ends and self.log.spacing[-1] <= self.watch.contact:
            ended = "contact"
        return ended

    # --- the loop -----------------------------------------------------------------------------
    def run(self, before: Callable[[Episode], None] | None = None,
            sensed: Callable[[Episode, list], None] | None = None,
            swum: Callable[[Episode, list, list], None] | None = None) -> str:
        """Decide and swim until the episode ends; returns (and keeps in .status) why it ended. The hooks
        run before each decision (checkpoints), after sensing (frames) and after each swim (progress)."""
        while True:
            if before is not None:
                before(self)
            decisions = self.sense()
            if sensed is not None:
                sensed(self, decisions)
            status = self.over(decisions)
            if status is None:
                actions = self.control(decisions)
                status = self.swim(actions, decisions)
                if swum is not None:
                    swum(self, decisions, actions)
            if status is not None:
                self.status = status
                return status

    # --- checkpoints --------------------------------------------------------------------------
    def save_state(self, path: Path, wall_seconds: float) -> None:
        """Write the log with the navigators' and the controllers' state (the body saves itself)."""
        arrays = {f"log.{k}": v for k, v in self.log.arrays().items()}
        arrays["log.wall_seconds"] = np.asarray(wall_seconds)
        if self.team is not None:
            arrays.update({f"nav.{k}": v for k, v in self.team.state().items()})
        for i, c in enumerate(self.controllers):
            if c is not None:
                arrays.update({f"ctrl{i}.{k}": np.asarray(v) for k, v in c.state().items()})
        write_npz(path, **arrays)

    def restore(self, state: Path) -> None:
        """The log, the navigators and the controllers as saved (the body is loaded by whoever made it)."""
        with np.load(state, allow_pickle=False) as npz:
            z = dict(npz)
        self.log = Log.from_arrays({k[4:]: v for k, v in z.items() if k.startswith("log.")})
        if self.team is not None:
            self.team.restore({k[4:]: v for k, v in z.items() if k.startswith("nav.")})
        for i, c in enumerate(self.controllers):
            if c is not None:
                c.reset()
                prefix = f"ctrl{i}."
                c.restore({k[len(prefix):]: v for k, v in z.items() if k.startswith(prefix)})
