"""Rigid immersed boundaries (walls, obstacles, caves): markers held by proportional-integral feedback.

Each step, with U_k the fluid velocity interpolated at marker k and E_k the accumulated slip
displacement (E_k += dt (U_k - U_b)), the boundary pushes the point force

    F_k = -(rho / dt) / a_k * [ beta (U_k - U_b) + (alpha / dt) E_k ]

into the fluid, where a_k = sum_l (J S)_kl is the row sum of the interpolate-after-spread
operator. The fluid's response to F is u += (dt/rho) S F, so the markers see (dt/rho) J S F;
dividing by the row sum makes every mode of the feedback loop see a gain in (0, 1], for
straight walls, corners and boundaries closer than a kernel width alike (the row sums run over
all rigid markers together). The integral term holds
a steady pressure load with zero slip. The loop's characteristic polynomial for a mode of
gain s is z^2 + (s (alpha + beta) - 2) z + 1 - s beta; with beta = 1, alpha = 1/2 its roots
are 0 and 1/2 at s = 1 and stay inside the unit circle for all s in (0, 1]. No stiffness
enters, so dt is limited by the fluid alone, unlike tethers or penalty springs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._jit import njit
from .delta import interpolate, interpolate_known, spread_known, stencils
from .errors import SolverInputError

BETA = 1.0
ALPHA = 0.5


@njit(cache=True)
def _feedback(u, v, bases, weights, dt, rho, ub, vb, row_sum, slip, velocity, forces):
    """One pass over the markers: interpolate U_k, accumulate E_k, write F_k (numpy's order of
    operations, element by element, so the bits are the ones the array expressions gave)."""
    interpolate_known(u, v, bases, weights, velocity)
    gain = -(rho / dt)
    integral = ALPHA / dt
    for k in range(bases.shape[0]):
        for c in range(2):
            slip_velocity = velocity[k, c] - (ub if c == 0 else vb)
            slip[k, c] += dt * slip_velocity
            forces[k, c] = gain / row_sum[k, c] * (BETA * slip_velocity + integral * slip[k, c])


@dataclass
class RigidBoundary:
    """Fixed markers, sampled at spacing <= h/2 so no fluid passes between kernels."""

    name: str
    points: np.ndarray
    velocity: tuple[float, float] = (0.0, 0.0)
    slip: np.ndarray = field(default=None)  # accumulated slip displacement E, part of the state

    def __post_init__(self) -> None:
        self.points = np.ascontiguousarray(self.points, dtype=np.float64)
        if self.points.ndim != 2 or self.points.shape[1] != 2 or len(self.points) == 0:
            raise SolverInputError(f"rigid '{self.name}'.points: need a non-empty (n, 2) array")
        if self.slip is None:
            self.slip = np.zeros_like(self.points)
        self.slip = np.ascontiguousarray(self.slip, dtype=np.float64)
        self.forces = np.zeros_like(self.points)
        self.marker_velocity = np.zeros_like(self.points)
        self._row_sum: np.ndarray | None = None

    def prepare(self, unit_u: np.ndarray, unit_v: np.ndarray, h: float) -> None:
        """Row sums of J S: interpolate the field that unit forces on every rigid marker spread.

        The sum must run over all rigid markers in the box, not only this boundary's: where two
        boundaries come within a kernel width of each other their feedback loops share fluid,
        and per-boundary sums would let the shared modes see a gain of up to 2."""
        rows = np.empty_like(self.points)
        interpolate(unit_u, unit_v, self.points, h, rows)
        self._row_sum = rows
        self._bases = np.empty((len(self.points), 4), np.int64)
        self._weights = np.empty((len(self.points), 4, 4))
        stencils(self.points, h, self._bases, self._weights)

    def feedback(self, u: np.ndarray, v: np.ndarray, h: float, dt: float, rho: float) -> np.ndarray:
        _feedback(u, v, self._bases, self._weights, dt, rho, float(self.velocity[0]), float(self.velocity[1]), self._row_sum,
                  self.slip, self.marker_velocity, self.forces)
        return self.forces

    def spread(self, fu: np.ndarray, fv: np.ndarray, h: float, scale: float) -> None:
        """fu, fv += scale * the feedback forces spread (delta.spread from the fixed stencils)."""
        spread_known(fu, fv, self._bases, self._weights, self.forces, h, scale)
