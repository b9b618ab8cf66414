"""The kinematic swimmer (`dynamics: kinematic`): a point that turns and swims towards the pilot, no fluid.

It stands in for the CFD swimmer so that planning can be tested and previewed; it is never the default.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..geometry import World
from ..scales import D0, PERIOD, QUARTER


class KinematicConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    dynamics: Literal["kinematic"] = "kinematic"
    speed_d0_per_period: float = Field(0.45, gt=0, description="forward speed; the authors' swimmer makes ~0.45 d0/T")
    turn_deg_per_decision: float = Field(
        4.5, gt=0, description="largest heading change per quarter period; 4.5 deg gives the paper's U-turn "
        "in ten periods",
    )
    substeps: int = Field(4, ge=1, description="integration steps per decision (T/4)")
    body_radius: float = Field(
        D0 / 2, ge=0, description="the centre keeps this far from walls, as the bell (radius d0/2) does"
    )


class KinematicSwimmer:
    """Heading turns towards the pilot at a bounded rate; speed falls with the cosine of the heading
    error (zero when the pilot is behind), so that the swimmer turns on the spot like the real one
    drifting. A move that would cross a wall (counted in `crossings`) or bring the centre within the body
    radius of one without moving away (counted in `contacts`) slides along one axis or is refused."""

    def __init__(self, world: World, position, heading: float = np.pi / 2,
                 config: KinematicConfig = KinematicConfig()):
        self.world = world
        self.config = config
        self.position = world.check_position(position, "start").copy()
        self.heading = float(heading)
        self.time = 0.0
        self.crossings = 0  # sub-steps whose straight move would have touched or crossed a wall
        self.contacts = 0  # sub-steps refused because the body would have pressed into a wall
        self.track = [self.position.copy()]

    def advance(self, pilot: np.ndarray) -> None:
        """Swim one decision interval T/4 towards `pilot`."""
        config = self.config
        dt = QUARTER / config.substeps
        speed = config.speed_d0_per_period * D0 / PERIOD
        max_turn = np.radians(config.turn_deg_per_decision) / config.substeps
        for _ in range(config.substeps):
            offset = np.asarray(pilot, dtype=float) - self.position
            bearing = np.arctan2(offset[1], offset[0])
            self.heading += float(np.clip(_wrap(bearing - self.heading), -max_turn, max_turn))
            error = _wrap(bearing - self.heading)
            # Never beyond the pilot: the swimmer would overshoot and turn back every step.
            stride = min(speed * dt * max(0.0, np.cos(error)), float(np.hypot(*offset)))
            self._move(stride * np.array([np.cos(self.heading), np.sin(self.heading)]))
            self.time += dt
            self.track.append(self.position.copy())

    def _move(self, step: np.ndarray) -> None:
        if not step.any():
            return
        here = self.position
        verdict = self._verdict(here, here + step)
        if verdict == "free":
            self.position = here + step
            return
        if verdict == "crossing":
            self.crossings += 1
        else:
            self.contacts += 1
        for axis in np.argsort(-np.abs(step)):
            slide = np.zeros(2)
            slide[axis] = step[axis]
            if slide.any() and self._verdict(here, here + slide) == "free":
                self.position = here + slide
                return

    def _verdict(self, here: np.ndarray, there: np.ndarray) -> str:
        if self.world.crosses(here, there):
            return "crossing"
        gap = self.world.wall_distance(there)
        if gap >= self.config.body_radius or gap > self.world.wall_distance(here):
            return "free"
        return "contact"


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2 * np.pi) - np.pi)
