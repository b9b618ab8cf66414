"""The kinematic swimmer (`dynamics: kinematic`): a point that turns and swims towards the pilot, no fluid.

It stands in for the CFD swimmer so that planning can be tested and previewed; it is never the default.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..geometry import World
from ..scales import D0, PERIOD, QUARTER

# The bell's steady A0 speed along a straight corridor's centreline against the corridor's width, d0/16
# (tools/corridor_speed.py at 20 T, the means of periods 10-20; 12 d0 stands for open water). Beside one
# wall alone it keeps its open-water speed (0.657 d0/T with the wall 1.15 d0 away, in an 8 d0 channel
# that gives 0.676 centred): what slows it is the channel, so the width counts both sides.
CHANNEL_SPEEDS = ((2.3, 0.306), (3.0, 0.446), (4.0, 0.551), (6.0, 0.641), (8.0, 0.676), (12.0, 0.702))


class KinematicConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    dynamics: Literal["kinematic"] = "kinematic"
    speeds: tuple[tuple[float, float], ...] = Field(
        CHANNEL_SPEEDS, min_length=1,
        description="(width of the water square to the heading, d0; steady forward speed, d0/T) pairs, widths "
        "rising: the bell between two walls is slower the narrower the channel (tools/corridor_speed.py); "
        "between the pairs the speed is interpolated, beyond the last it is the last's",
    )
    spin_up: float = Field(
        3.0, gt=0, description="periods over which the speed relaxes to the steady one (the bell from rest reaches "
        "nine tenths of its open-water speed in some 8 T)",
    )
    turn_deg_per_decision: float = Field(
        3.2, gt=0, description="largest heading change per quarter period; the bell's U-turn under A1 from rest takes "
        "some 14 periods",
    )
    substeps: int = Field(4, ge=1, description="integration steps per decision (T/4)")
    body_radius: float = Field(
        D0 / 2, ge=0, description="the centre keeps this far from walls, as the bell (radius d0/2) does"
    )


class KinematicSwimmer:
    """Heading turns towards the pilot at a bounded rate; the speed relaxes towards the bell's steady
    speed in the channel it is in, times the cosine of the heading error (zero when the pilot is
    behind), so that the swimmer slows as it turns, as the real one does. A move that would cross a
    wall (counted in `crossings`) or bring the centre within the body radius of one without moving
    away (counted in `contacts`) slides along the wall, else along one axis, or is refused."""

    def __init__(self, world: World, position, heading: float = np.pi / 2,
                 config: KinematicConfig = KinematicConfig()):
        self.world = world
        self.config = config
        self._widths, self._speeds = (np.array(column, dtype=float) for column in zip(*config.speeds))
        self.position = world.check_position(position, "start").copy()
        self.heading = float(heading)
        self.speed = 0.0  # forward, domain units per unit time: it lags the steady speed (spin_up)
        self.time = 0.0
        self.crossings = 0  # sub-steps whose straight move would have touched or crossed a wall
        self.contacts = 0  # sub-steps refused because the body would have pressed into a wall
        self.track = [self.position.copy()]

    def advance(self, pilot: np.ndarray) -> None:
        """Swim one decision interval T/4 towards `pilot`."""
        config = self.config
        dt = QUARTER / config.substeps
        reach = self._widths[-1] * D0 / 2
        relax = 1.0 - np.exp(-dt / (config.spin_up * PERIOD))
        max_turn = np.radians(config.turn_deg_per_decision) / config.substeps
        for _ in range(config.substeps):
            offset = np.asarray(pilot, dtype=float) - self.position
            bearing = np.arctan2(offset[1], offset[0])
            self.heading += float(np.clip(_wrap(bearing - self.heading), -max_turn, max_turn))
            error = _wrap(bearing - self.heading)
            width = self.world.width_across(self.position, self.heading, reach) / D0
            steady = float(np.interp(width, self._widths, self._speeds)) * D0 / PERIOD * max(0.0, np.cos(error))
            self.speed += relax * (steady - self.speed)
            # Never beyond the pilot: the swimmer would overshoot and turn back every step.
            stride = min(self.speed * dt, float(np.hypot(*offset)))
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
        # Slide along the wall (the step less its part towards the nearest boundary point, nudged off it),
        # else along one axis. Axis slides alone held a point pressed against a wall at a shallow angle
        # still for good (explore_team3 tuning cave 10001, 750 T).
        slides = []
        normal = self.world.away_from_wall(here)
        if normal is not None:
            tangent = step - min(0.0, float(step @ normal)) * normal
            slides.append(tangent + 0.05 * np.hypot(*step) * normal)
        for axis in np.argsort(-np.abs(step)):
            slide = np.zeros(2)
            slide[axis] = step[axis]
            slides.append(slide)
        for slide in slides:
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
