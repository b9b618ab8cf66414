"""A Gymnasium environment on the real solver: one step is one decision (T/4) of the episode loop
(jellymission.episode), with the action given from outside."""

from __future__ import annotations

from dataclasses import asdict

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..controllers.policy import observation
from ..episode import Episode, bell_in
from ..errors import ConfigError
from ..geometry import World
from ..scales import D0
from ..swimmer.sensors import check_name
from ..swimmer.state import STATE_KINDS, RewardConstants, rewards
from ..swimmer.swimmer import FlowParameters, Record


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
        self.episode: Episode | None = None

    @property
    def swimmer(self):
        return None if self.episode is None else self.episode.body.swimmer

    def _scene(self, options: dict) -> tuple[World, np.ndarray, float, np.ndarray]:
        rng = self.np_random
        box = np.array(self.flow.lengths)
        world = options.get("world") or World(domain=(0.0, 0.0, *self.flow.lengths), source="open water")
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
        return world, start, float(heading), world.check_position(target, "target")

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        world, start, heading, self.target = self._scene(options or {})
        body, watch = bell_in(world, start, heading, self.flow)
        self.episode = Episode(body, target=self.target, watch=watch).start()
        row = self.episode.log.rows[-1]
        obs = observation(self.episode.log.rows, self.target, self.kind, self.sensor).astype(np.float32)
        return obs, {"record": asdict(Record.from_row(row)), "row": row, "distance": float(np.hypot(*(self.target - start))),
                     "end": None}

    def step(self, action):
        if self.episode is None:
            raise RuntimeError("call reset() before step()")
        end = self.episode.swim(int(action))
        rows = self.episode.log.rows
        pair = np.array(rows[-2:])
        obs = observation(pair, self.target, self.kind, self.sensor).astype(np.float32)
        reward, done = rewards(pair, self.target, self.constants)
        if done[-1]:
            end = "target"
        if end is None and self.episode.log.decisions >= self.max_decisions:
            end = "period_limit"
        record = Record.from_row(rows[-1])
        info = {"record": asdict(record), "row": rows[-1], "distance": float(np.hypot(*(self.target - record.centre))),
                "end": end}
        return obs, float(reward[-1]), bool(done[-1]), end not in (None, "target"), info
