"""The fluid the bell swims in: Reynolds number, grid resolution, periodic box, time stepping and wall
contact, checked when made, and the grid they give. Light to import (numpy and the solver's grid), so
that checking a mission does not load the solver."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solvers.errors import SolverInputError
from solvers.grid import Grid

from ..scales import D0, PERIOD, QUARTER
from .stepping import RESOLUTIONS, preset

RHO = 100.0


@dataclass(frozen=True)
class FlowParameters:
    reynolds: float = 100.0
    resolution: int = 16  # grid cells per bell diameter d0
    # the periodic fluid box: a side (a square box, as every caller that reads it as a float
    # expects) or (Lx, Ly) for a rectangle; read `lengths` to handle both
    box: float | tuple[float, float] = 1.6
    stepping: str = "reference"  # a preset of stepping.py: "reference" or "fast"
    dt: float | None = None  # None: the preset's for this resolution
    coupling: str | None = None  # "explicit", "implicit" or "predicted"; None: the preset's for this resolution
    contact: float = 0.0  # strength of the walls' short-range repulsion on the bell (solvers/contact.py); 0: off

    def __post_init__(self) -> None:
        box = self.box
        if not np.isscalar(box):
            pair = tuple(float(v) for v in box)
            if len(pair) != 2:
                raise SolverInputError(f"box: give a side or (Lx, Ly), got {box!r}")
            # a square given as a pair is the square: the float form keeps its callers and its bits
            object.__setattr__(self, "box", pair[0] if pair[0] == pair[1] else pair)
        if not all(np.isfinite(v) and v > 0 for v in self.lengths):
            raise SolverInputError(f"box: sides must be positive, got {self.box!r}")
        if not (np.isfinite(self.reynolds) and self.reynolds > 0):
            raise SolverInputError(f"reynolds: must be positive, got {self.reynolds!r}")
        if self.resolution not in RESOLUTIONS:
            raise SolverInputError(f"resolution: cells per d0 must be 8, 16, 32 or 64, got {self.resolution}")
        preset(self.stepping, self.resolution)  # an unknown preset fails here, naming the field
        if self.dt is not None and not (np.isfinite(self.dt) and 0 < self.dt <= QUARTER):
            raise SolverInputError(f"dt: must lie in (0, T/4], got {self.dt!r}")
        if self.dt is not None and abs(QUARTER / self.dt - round(QUARTER / self.dt)) > 1e-9 * QUARTER / self.dt:
            raise SolverInputError(f"dt: must divide a decision (T/4 = {QUARTER:g}) into whole steps, got {self.dt!r}")
        if self.coupling not in (None, "explicit", "implicit", "predicted"):
            raise SolverInputError(f"coupling: must be explicit, implicit or predicted, got {self.coupling!r}")
        if not (np.isfinite(self.contact) and self.contact >= 0):
            raise SolverInputError(f"contact: must be >= 0 (0: off), got {self.contact!r}")

    @property
    def step(self) -> float:
        return preset(self.stepping, self.resolution)[1] if self.dt is None else self.dt

    @property
    def coupling_scheme(self) -> str:
        return preset(self.stepping, self.resolution)[0] if self.coupling is None else self.coupling

    @property
    def mu(self) -> float:
        """Re = U d0 / nu with U = f d0, so mu = rho f d0^2 / Re (0.005 at Re = 100)."""
        return RHO * (1.0 / PERIOD) * D0**2 / self.reynolds

    @property
    def lengths(self) -> tuple[float, float]:
        """(Lx, Ly) of the fluid box, square or not."""
        return (self.box, self.box) if np.isscalar(self.box) else self.box

    @property
    def square(self) -> bool:
        return np.isscalar(self.box)

    def grid(self) -> Grid:
        lx, ly = self.lengths
        if self.square:
            return Grid(int(round(lx * self.resolution / D0)), lx)
        return Grid(int(round(lx * self.resolution / D0)), lx, int(round(ly * self.resolution / D0)))
