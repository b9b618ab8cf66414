"""A Gymnasium environment on the real solver: one step is one decision (T/4) of a swimmer in a World."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from scipy.spatial import cKDTree

from solvers import RigidBoundary

from ..errors import ConfigError
from ..geometry import World
from ..geometry.markers import sample
from ..scales import D0
from ..swimmer.sensors import check_name
from ..swimmer.state import STATE_KINDS, RewardConstants, rewards, states
from ..swimmer.swimmer import FlowParameters, Swimmer

# The bell must stay this far (in cells) from a rigid boundary: at 2h the two delta kernels touch and
# the rigid forcing starts holding the bell (the Swimmer refuses to start closer, for the same reason).
CONTACT_CELLS = 2.0
# ... and this far (in d0) from the edge of the periodic box, beyond which it would meet its own wake.
BOX_MARGIN_D0 = 1.0


@dataclass(frozen=True)
class Scene:
    """Where an episode happens: the world (None: open water), the start, the initial heading (radians)."""

    world: World | None
    start: np.ndarray
    heading: float


def open_water(box) -> World:
    """Open water filling the box: a side, or (Lx, Ly)."""
    lx, ly = (box, box) if np.isscalar(box) else box
    return World(domain=(0.0, 0.0, lx, ly), source="open water")


def check_world(world: World | None, flow: FlowParameters) -> World:
    """The world, which must fit in the solver's periodic box [0, Lx] x [0, Ly]."""
    if world is None:
        return open_water(flow.box)
    xmin, ymin, xmax, ymax = world.domain
    lx, ly = flow.lengths
    if xmin < 0 or ymin < 0 or xmax > lx + 1e-12 or ymax > ly + 1e-12:
        raise ConfigError(f"world: domain {world.domain} does not fit in the solver box [0, {lx:g}] x [0, {ly:g}]")
    return world


def rigids(world: World, flow: FlowParameters) -> list[RigidBoundary]:
    """The world's boundaries as IB rigid markers at h/2, one RigidBoundary per line."""
    spacing = flow.grid().h / 2
    return [RigidBoundary(f"boundary{i}", sample([line], spacing).points) for i, line in enumerate(world.boundary_lines)]


def make_swimmer(scene: Scene, flow: FlowParameters) -> tuple[Swimmer, "Watch"]:
    """A Swimmer at the scene's start among the world's rigid boundaries, and the watch that ends its episode."""
    world = check_world(scene.world, flow)
    walls = rigids(world, flow)
    swimmer = Swimmer(scene.start, scene.heading, flow, rigids=walls)
    return swimmer, Watch(walls, flow)


class Watch:
    """Why an episode cannot go on: the bell touches a rigid boundary, or it nears the box edge."""

    def __init__(self, walls: list[RigidBoundary], flow: FlowParameters):
        points = np.concatenate([w.points for w in walls]) if walls else np.zeros((0, 2))
        self.tree = cKDTree(points) if len(points) else None
        self.contact = CONTACT_CELLS * flow.grid().h
        self.box = np.array(flow.lengths)  # (Lx, Ly)
        self.margin = BOX_MARGIN_D0 * D0

    def gap(self, bell_points: np.ndarray) -> float:
        """Closest distance from the bell to any rigid marker (inf in open water)."""
        return float(self.tree.query(bell_points)[0].min()) if self.tree is not None else float("inf")

    def end(self, bell_points: np.ndarray) -> str | None:
        if self.gap(bell_points) <= self.contact:
            return "contact"
        if bell_points.min() < self.margin or np.any(bell_points.max(axis=0) > self.box - self.margin):
            return "box"
        return None


def observation(rows: np.ndarray, target, kind: str, sensor: str) -> np.ndarray:
    """The state for the last row; with a single row (before any decision) the swimmer is at rest, so
    the row stands for its own predecessor (zero velocity and rotation)."""
    rows = np.asarray(rows, float)
    last = rows[-2:] if len(rows) >= 2 else np.vstack([rows[-1:], rows[-1:]])
    return states(last, target, kind, sensor)[-1]


class SwimmerEnv(gym.Env):
    """Observation: the force15 (15) or baseline12 (12) state with the chosen sensor; actions A0..A3.

    reset(options=...) takes "world" (a World; None is open water in the box), "start" (x, y),
    "heading" (degrees, counter-clockwise from +x) and "target" (x, y); what is not given is drawn
    from the seed: open water, a start in the box's middle, any heading, a target 3-6 d0 away.
    Terminated: the target is reached (distance below the reward's done distance). Truncated: the
    period limit, the bell touching a rigid boundary, or the bell nearing the periodic box's edge.
    info holds the raw Record as a dict (Record(**info["record"]) rebuilds it; a dict of arrays is what
    Gymnasium's checker can compare), its row, the distance to the target and why the episode ended.
    """

    metadata = {"render_modes": []}

    def __init__(self, state: str = "force15", sensor: str = "pressure_skin",
                 flow: FlowParameters = FlowParameters(stepping="fast"), max_periods: float = 60.0,
                 reward: RewardConstants = RewardConstants()):
        if state not in STATE_KINDS:
            raise ConfigError(f"state: must be one of {', '.join(STATE_KINDS)}, got {state!r}")
        self.kind, self.sensor = state, check_name(sensor)
        self.flow, self.constants = flow, reward
        self.max_decisions = int(round(4 * max_periods))
        self.observation_space = spaces.Box(-np.inf, np.inf, (STATE_KINDS[state],), np.float32)
        self.action_space = spaces.Discrete(4)
        self.swimmer: Swimmer | None = None

    def _scene(self, options: dict) -> tuple[Scene, np.ndarray]:
        rng = self.np_random
        box = np.array(self.flow.lengths)
        world = check_world(options.get("world"), self.flow)
        start = options.get("start")
        if start is None:
            start = rng.uniform(0.4 * box, 0.6 * box, 2)
        start = world.check_position(start, "start")
        heading = options.get("heading")
        heading = rng.uniform(-np.pi, np.pi) if heading is None else np.radians(float(heading))
        target = options.get("target")
        if target is None:
            r, a = rng.uniform(3 * D0, 6 * D0), rng.uniform(-np.pi, np.pi)
            target = np.clip(start + r * np.array([np.cos(a), np.sin(a)]), 0.15 * box, 0.85 * box)
        return Scene(world, start, float(heading)), world.check_position(target, "target")

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        scene, self.target = self._scene(options or {})
        self.swimmer, self.watch = make_swimmer(scene, self.flow)
        record = self.swimmer.record_now()
        self.rows = [record.as_row()]
        obs = observation(np.array(self.rows), self.target, self.kind, self.sensor).astype(np.float32)
        return obs, {"record": asdict(record), "row": self.rows[-1], "distance": float(np.hypot(*(self.target - scene.start))),
                     "end": None}

    def step(self, action):
        if self.swimmer is None:
            raise RuntimeError("call reset() before step()")
        record = self.swimmer.decide(int(action))
        self.rows.append(record.as_row())
        pair = np.array(self.rows[-2:])
        obs = observation(pair, self.target, self.kind, self.sensor).astype(np.float32)
        reward, done = rewards(pair, self.target, self.constants)
        end = "target" if done[-1] else self.watch.end(self.swimmer.bell.points)
        if end is None and len(self.rows) - 1 >= self.max_decisions:
            end = "periods"
        info = {"record": asdict(record), "row": self.rows[-1], "distance": float(np.hypot(*(self.target - record.centre))),
                "end": end}
        return obs, float(reward[-1]), bool(done[-1]), end not in (None, "target"), info
