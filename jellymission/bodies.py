"""What swims in an episode, behind one interface: the bell in the fluid, or the kinematic preview.

Both report in the world's coordinates; the fluid box's frame differs from the world's by `origin`
(the world point at the box's (0, 0)), and only this module crosses between the two.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from solvers import vorticity

from .files import write_npz
from .geometry import World
from .planning.kinematic import KinematicSwimmer
from .swimmer.swimmer import ROW_FIELDS, Swimmer

# columns of a ROW_FIELDS row that hold x or y coordinates: shifted between the box's and the world's frame
_X = [ROW_FIELDS.index(n) for n in ("left_x", "apex_x", "right_x", "centre_x")]
_Y = [ROW_FIELDS.index(n) for n in ("left_y", "apex_y", "right_y", "centre_y")]
MAX_FRAME = 256  # pixels per side of a stored vorticity image


def to_world(row: np.ndarray, origin: np.ndarray) -> np.ndarray:
    row = np.array(row, dtype=float)
    row[_X] += origin[0]
    row[_Y] += origin[1]
    return row


class FluidBody:
    """The bell in the immersed-boundary solver, one decision (T/4) per step()."""

    kind = "fluid"

    def __init__(self, swimmer: Swimmer, origin=(0.0, 0.0)):
        self.swimmer = swimmer
        self.origin = np.asarray(origin, dtype=float)  # the world point at the fluid box's (0, 0)

    def first_row(self) -> np.ndarray:
        return to_world(self.swimmer.record_now().as_row(), self.origin)

    def step(self, action: int, pilot: np.ndarray) -> np.ndarray:
        return to_world(self.swimmer.decide(action).as_row(), self.origin)

    @property
    def time(self) -> float:
        return self.swimmer.sim.time

    @property
    def contact_steps(self) -> int:
        """Time steps in which the walls' repulsion pushed the bell (solver.contact); 0: it changed nothing."""
        return self.swimmer.sim.contact_steps

    def shape(self) -> np.ndarray:
        return self.swimmer.bell.points + self.origin

    def vorticity(self) -> np.ndarray:
        """Vorticity at the cell corners as [row = y, col = x], at most MAX_FRAME pixels a side, float16."""
        sim = self.swimmer.sim
        w = vorticity(sim.u, sim.v, sim.grid.h).T
        stride = max(1, w.shape[0] // MAX_FRAME)
        return w[::stride, ::stride].astype(np.float16)

    def save(self, path: Path) -> None:
        self.swimmer.save(path)

    @classmethod
    def load(cls, path: Path, origin=(0.0, 0.0)) -> FluidBody:
        return cls(Swimmer.load(path), origin)


class KinematicBody:
    """The kinematic preview: a point that turns and swims towards the pilot, no fluid and no actions."""

    kind = "kinematic"

    def __init__(self, world: World, start: np.ndarray, heading: float):
        self.swimmer = KinematicSwimmer(world, start, heading)

    def _row(self) -> np.ndarray:
        s = self.swimmer
        row = np.full(len(ROW_FIELDS), np.nan)
        row[ROW_FIELDS.index("time")] = s.time
        row[ROW_FIELDS.index("centre_x")], row[ROW_FIELDS.index("centre_y")] = s.position
        # the apex stands one bell radius ahead, so that the axis (centre -> apex) gives the heading
        apex = s.position + 0.05 * np.array([np.cos(s.heading), np.sin(s.heading)])
        row[ROW_FIELDS.index("apex_x")], row[ROW_FIELDS.index("apex_y")] = apex
        return row

    def first_row(self) -> np.ndarray:
        return self._row()

    def step(self, action: int, pilot: np.ndarray) -> np.ndarray:
        self.swimmer.advance(pilot)
        return self._row()

    @property
    def time(self) -> float:
        return self.swimmer.time

    def shape(self) -> np.ndarray:
        return self.swimmer.position[None, :].copy()

    def vorticity(self) -> None:
        return None

    def save(self, path: Path) -> None:
        s = self.swimmer
        write_npz(path, position=s.position, heading=np.array(s.heading), time=np.array(s.time),
                  crossings=np.array(s.crossings), contacts=np.array(s.contacts), track=np.asarray(s.track))

    @classmethod
    def load(cls, path: Path, world: World, start: np.ndarray, heading: float) -> KinematicBody:
        body = cls(world, start, heading)
        z = np.load(path, allow_pickle=False)
        s = body.swimmer
        s.position = z["position"].copy()
        s.heading = float(z["heading"])
        s.time = float(z["time"])
        s.crossings, s.contacts = int(z["crossings"]), int(z["contacts"])
        s.track = [p.copy() for p in z["track"]]
        return body
