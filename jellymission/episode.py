"""One episode of the swimmer: the loop that `run`, `evaluate`, `collect` and the Gymnasium env share.

Each decision k (a quarter period, T/4) is one pass of `Episode.run`:

1. sense and plan: the navigator looks from the mass centre, updates its maze and plans a Decision
   (mode, pilot, goal, path, coverage); without a navigator the pilot is the episode's fixed target;
2. stop when the trip is over (the navigator says arrived, home or unreachable) or the period limit
   is reached;
3. control: the controller picks the action from the rows and the decision (`Episode.swim` takes one
   from outside instead: the Gymnasium env, a caller stepping by hand);
4. swim: the body advances one decision, giving row k + 1 and the bell's shape;
5. record: the log appends what the outputs, the recording and a checkpoint need, and the watch ends
   the episode when the bell touches a boundary or nears the fluid box's edge (where it asks to), and
   always when the bell comes within the kernel width of the box's edge (`left_box`).

The log is one declared dataclass: it saves and restores itself, so that an episode resumed from a
checkpoint (the body, the navigator, the controller and the log) ends exactly as an unbroken one.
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
from .scales import D0, PERIOD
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


@dataclass
class Log:
    """Everything an episode keeps: one entry per state (rows, shapes, gaps) or per decision (the rest)."""

    rows: list[np.ndarray] = _kept(_STACK)  # ROW_FIELDS rows, world frame; row 0 the bell at rest
    shapes: list[np.ndarray] = _kept(_STACK)  # the bell's markers (the kinematic preview: its point)
    gaps: list[float] = _kept(_STACK)  # least distance from the bell to a boundary marker (with a watch)
    modes: list[str] = _kept(_STRINGS)  # the navigator's mode at each decision
    pilots: list[np.ndarray] = _kept(_STACK)  # (2,) each, NaN where the trip had ended
    goals: list[np.ndarray] = _kept(_STACK)
    coverages: list[float] = _kept(_STACK)
    paths: list[np.ndarray] = _kept(_RAGGED)  # the planned path at each decision
    seen_at: np.ndarray = _kept(_ARRAY, lambda: np.zeros(0, np.int64))  # decision each sensor marker was first seen
    observed_at: np.ndarray = _kept(_ARRAY, lambda: np.zeros(0, np.int64))  # ... each maze cell first observed
    explored_at: float = field(default=np.nan, metadata={"how": _SCALAR})  # t/T the whole boundary was seen
    events: list[tuple[int, str]] = _kept(_EVENTS)
    wall_seconds: float = field(default=0.0, metadata={"how": _SCALAR})  # before the current segment

    @property
    def decisions(self) -> int:
        return len(self.rows) - 1

    def arrays(self) -> dict[str, np.ndarray]:
        out = {}
        for f in fields(self):
            value, how = getattr(self, f.name), f.metadata["how"]
            if how == _STACK:
                out[f.name] = np.array(value)
            elif how == _RAGGED:
                out[f"{f.name}.lengths"] = np.array([len(v) for v in value], dtype=np.int64)
                out[f.name] = np.concatenate(value) if value else np.zeros((0, 2))
            elif how == _STRINGS:
                out[f.name] = np.array(value, dtype=str)
            elif how == _EVENTS:
                out[f"{f.name}.at"] = np.array([e[0] for e in value], dtype=np.int64)
                out[f"{f.name}.text"] = np.array([e[1] for e in value], dtype=str)
            else:
                out[f.name] = np.asarray(value)
        return out

    @classmethod
    def from_arrays(cls, z: dict[str, np.ndarray]) -> Log:
        values = {}
        for f in fields(cls):
            how = f.metadata["how"]
            if how == _STACK:
                values[f.name] = list(z[f.name])
            elif how == _RAGGED:
                lengths = z[f"{f.name}.lengths"]
                values[f.name] = np.split(z[f.name], np.cumsum(lengths)[:-1]) if len(lengths) else []
            elif how == _STRINGS:
                values[f.name] = [str(v) for v in z[f.name]]
            elif how == _EVENTS:
                values[f.name] = [(int(a), str(b)) for a, b in zip(z[f"{f.name}.at"], z[f"{f.name}.text"])]
            elif how == _SCALAR:
                values[f.name] = float(z[f.name])
            else:
                values[f.name] = z[f.name]
        return cls(**values)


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
    """A body swimming under a controller: navigated (a Navigator plans every decision) or towards a fixed
    target (the pilot is the target), until the trip ends, the watch stops it, or the period limit."""

    def __init__(self, body, controller: Controller | None = None, navigator: Navigator | None = None,
                 target=None, watch: Watch | None = None, periods: float = np.inf):
        self.body, self.controller, self.navigator, self.watch = body, controller, navigator, watch
        self.target = None if target is None else np.asarray(target, float)
        self.limit = periods * PERIOD
        self.log = Log()
        self.status: str | None = None
        self.message: str | None = None

    def start(self) -> Episode:
        """The log of a fresh episode: the bell at rest."""
        if self.controller is not None:
            self.controller.reset()
        self.log = Log(rows=[self.body.first_row()], shapes=[self.body.shape()])
        if self.navigator is not None:
            self.log.seen_at = np.full(len(self.navigator.seen.seen), -1, dtype=np.int64)
            self.log.observed_at = np.full(self.navigator.maze.size, -1, dtype=np.int64)
        if self.watch is not None:
            self.log.gaps.append(self.watch.gap(self.log.shapes[-1]))
        return self

    # --- one decision -------------------------------------------------------------------------
    @property
    def position(self) -> np.ndarray:
        return self.log.rows[-1][[COL["centre_x"], COL["centre_y"]]]

    def sense(self) -> Decision:
        """Step 1: the navigator's decision at the current state (recorded), or the fixed target's."""
        log, k = self.log, self.log.decisions
        if self.navigator is None:
            return Decision("target", self.target, self.target, np.zeros((0, 2)), 0.0)
        nav = self.navigator
        before = nav.mode
        decision = nav.decide(self.position)
        log.seen_at[(log.seen_at < 0) & nav.seen.seen] = k
        log.observed_at[(log.observed_at < 0) & nav.maze.observed] = k
        t = self.body.time / PERIOD
        if np.isnan(log.explored_at) and nav.seen.complete:
            log.explored_at = t
            log.events.append((k, f"whole boundary seen at {t:.2f} T"))
        if decision.mode != before or k == 0:
            log.events.append((k, f"{decision.mode} at {t:.2f} T"))
        log.modes.append(decision.mode)
        nan2 = np.full(2, np.nan)
        log.pilots.append(nan2 if decision.pilot is None else np.asarray(decision.pilot, float))
        log.goals.append(nan2 if decision.goal is None else np.asarray(decision.goal, float))
        log.coverages.append(decision.coverage)
        log.paths.append(np.asarray(decision.path, float).reshape(-1, 2))
        return decision

    def over(self, decision: Decision) -> str | None:
        """Step 2: why the episode ends before this decision, if it does."""
        if self.navigator is not None and decision.pilot is None:  # the navigator ended the trip
            return "home" if decision.mode == "arrived" and self.navigator.target is None else decision.mode
        if self.body.time >= self.limit - _EPS:
            return "period_limit"
        return None

    def control(self, decision: Decision) -> int:
        """Step 3: the controller's action (-1 for the kinematic preview, which has no actions)."""
        if self.body.kind == "kinematic":
            return -1
        return self.controller.steer(self.log.rows, decision)

    def swim(self, action: int, decision: Decision | None = None) -> str | None:
        """Steps 4 and 5: one decision of the body, recorded; why the episode ends after it, if it does."""
        pilot = self.target if decision is None else decision.pilot
        try:
            row = self.body.step(action, pilot)
        except LeftBoxError as e:  # the solver stops a bell that crossed the edge within one decision
            self.message = str(e)
            return "left_box"
        except BlowUpError as e:
            self.message = str(e)
            return "blew_up"
        self.log.rows.append(row)
        self.log.shapes.append(self.body.shape())
        if self.watch is None:
            return None
        gap = self.watch.gap(self.log.shapes[-1])
        self.log.gaps.append(gap)
        return self.watch.end(self.log.shapes[-1], gap)

    # --- the loop -----------------------------------------------------------------------------
    def run(self, before: Callable[[Episode], None] | None = None,
            sensed: Callable[[Episode, Decision], None] | None = None,
            swum: Callable[[Episode, Decision, int], None] | None = None) -> str:
        """Decide and swim until the episode ends; returns (and keeps in .status) why it ended. The hooks
        run before each decision (checkpoints), after sensing (frames) and after each swim (progress)."""
        while True:
            if before is not None:
                before(self)
            decision = self.sense()
            if sensed is not None:
                sensed(self, decision)
            status = self.over(decision)
            if status is None:
                action = self.control(decision)
                status = self.swim(action, decision)
                if swum is not None:
                    swum(self, decision, action)
            if status is not None:
                self.status = status
                return status

    # --- checkpoints --------------------------------------------------------------------------
    def save_state(self, path: Path, wall_seconds: float) -> None:
        """Write the log with the navigator's and the controller's state (the body saves itself)."""
        arrays = {f"log.{k}": v for k, v in self.log.arrays().items()}
        arrays["log.wall_seconds"] = np.asarray(wall_seconds)
        if self.navigator is not None:
            arrays.update({f"nav.{k}": v for k, v in self.navigator.state().items()})
        if self.controller is not None:
            arrays.update({f"ctrl.{k}": np.asarray(v) for k, v in self.controller.state().items()})
        write_npz(path, **arrays)

    def restore(self, state: Path) -> None:
        """The log, the navigator and the controller as saved (the body is loaded by whoever made it)."""
        with np.load(state, allow_pickle=False) as npz:
            z = dict(npz)
        self.log = Log.from_arrays({k[4:]: v for k, v in z.items() if k.startswith("log.")})
        if self.navigator is not None:
            self.navigator.restore({k[4:]: v for k, v in z.items() if k.startswith("nav.")})
        if self.controller is not None:
            self.controller.reset()
            self.controller.restore({k[5:]: v for k, v in z.items() if k.startswith("ctrl.")})
