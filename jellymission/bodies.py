"""What swims in an episode, behind one interface: the bells in the fluid, or the kinematic preview.

Either is a team of n >= 1 bells that decide together each quarter: one row, one shape and one action
a bell. Both report in the world's coordinates; the fluid box's frame differs from the world's by `origin`
(the world point at the box's (0, 0)), and only this module crosses between the two.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from solvers import vorticity

from .files import write_npz
from .geometry import World
from .planning.kinematic import KinematicSwimmer
from .scales import QUARTER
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
    """The bells (one or a team) in the immersed-boundary solver, one decision (T/4) per step()."""

    kind = "fluid"

    def __init__(self, swimmer: Swimmer, origin=(0.0, 0.0)):
        self.swimmer = swimmer
        self.origin = np.asarray(origin, dtype=float)  # the world point at the fluid box's (0, 0)

    @property
    def n(self) -> int:
        return len(self.swimmer.bells)

    def first_rows(self) -> list[np.ndarray]:
        return [to_world(self.swimmer.record_now(k).as_row(), self.origin) for k in range(self.n)]

    def step(self, actions, pilots) -> list[np.ndarray]:
        return [to_world(r.as_row(), self.origin) for r in self.swimmer.decide_all(actions)]

    @property
    def time(self) -> float:
        return self.swimmer.sim.time

    @property
    def contact_steps(self) -> np.ndarray:
        """Per bell: time steps in which the walls' or another bell's repulsion pushed it (solver.contact);
        0: it changed nothing."""
        return self.swimmer.sim.body_contact_steps

    @property
    def between_steps(self) -> int:
        """Time steps in which two bells pushed each other apart."""
        return self.swimmer.sim.between_steps

    def shapes(self) -> list[np.ndarray]:
        return [b.points + self.origin for b in self.swimmer.bells]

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
    """The kinematic preview: points that turn and swim towards their pilots, no fluid and no actions
    (nor any effect of one point on another)."""

    kind = "kinematic"

    def __init__(self, world: World, starts, headings):
        starts = np.atleast_2d(np.asarray(starts, dtype=float))
        headings = np.broadcast_to(np.asarray(headings, dtype=float), (len(starts),))
        self.swimmers = [KinematicSwimmer(world, s, float(a)) for s, a in zip(starts, headings)]

    @property
    def n(self) -> int:
        return len(self.swimmers)

    @property
    def swimmer(self) -> KinematicSwimmer:
        """The first point (a team of one's only one)."""
        return self.swimmers[0]

    @staticmethod
    def _row(s: KinematicSwimmer) -> np.ndarray:
        row = np.full(len(ROW_FIELDS), np.nan)
        row[ROW_FIELDS.index("time")] = s.time
        row[ROW_FIELDS.index("centre_x")], row[ROW_FIELDS.index("centre_y")] = s.position
        # the apex stands one bell radius ahead, so that the axis (centre -> apex) gives the heading
        apex = s.position + 0.05 * np.array([np.cos(s.heading), np.sin(s.heading)])
        row[ROW_FIELDS.index("apex_x")], row[ROW_FIELDS.index("apex_y")] = apex
        return row

    def first_rows(self) -> list[np.ndarray]:
        return [self._row(s) for s in self.swimmers]

    def step(self, actions, pilots) -> list[np.ndarray]:
        for s, pilot in zip(self.swimmers, pilots):
            if pilot is None or np.isnan(pilot).any():  # a point whose trip is over stays where it is,
                for _ in range(s.config.substeps):    # its clock ticking as a swimming one's does
                    s.time += QUARTER / s.config.substeps
                    s.track.append(s.position.copy())
            else:
                s.advance(pilot)
        return self.first_rows()

    @property
    def time(self) -> float:
        return self.swimmers[0].time

    def shapes(self) -> list[np.ndarray]:
        return [s.position[None, :].copy() for s in self.swimmers]

    def vorticity(self) -> None:
        return None

    def save(self, path: Path) -> None:
        arrays = {}
        for k, s in enumerate(self.swimmers):
            arrays.update({f"{k}.position": s.position, f"{k}.heading": np.array(s.heading),
                           f"{k}.speed": np.array(s.speed), f"{k}.time": np.array(s.time), f"{k}.crossings": np.array(s.crossings),
                           f"{k}.contacts": np.array(s.contacts), f"{k}.track": np.asarray(s.track)})
        write_npz(path, **arrays)

    @classmethod
    def load(cls, path: Path, world: World, starts, headings) -> KinematicBody:
        body = cls(world, starts, headings)
        z = np.load(path, allow_pickle=False)
        for k, s in enumerate(body.swimmers):
            s.position = z[f"{k}.position"].copy()
            s.heading = float(z[f"{k}.heading"])
            s.speed = float(z[f"{k}.speed"])
            s.time = float(z[f"{k}.time"])
            s.crossings, s.contacts = int(z[f"{k}.crossings"]), int(z[f"{k}.contacts"])
            s.track = [p.copy() for p in z[f"{k}.track"]]
        return body
