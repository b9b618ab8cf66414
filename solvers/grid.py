"""The uniform periodic staggered (MAC) grid that every other solver piece lives on.

Layout, with h = L / n and indices i (x) and j (y), arrays shaped (n, n) as [i, j]:
    u[i, j] at (i h,       (j + 1/2) h)   x-faces
    v[i, j] at ((i + 1/2) h, j h)         y-faces
    p[i, j] at ((i + 1/2) h, (j + 1/2) h) cell centres
A staggered grid keeps the discrete divergence of the projected velocity exactly zero and
has no checkerboard pressure mode, which is what keeps volume inside a membrane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SolverInputError


@dataclass(frozen=True)
class Grid:
    n: int
    length: float

    def __post_init__(self) -> None:
        if not isinstance(self.n, (int, np.integer)) or self.n < 8:
            raise SolverInputError(f"grid.n: must be an integer >= 8, got {self.n!r}")
        if self.n & (self.n - 1):
            raise SolverInputError(f"grid.n: must be a power of two for the FFT solver, got {self.n}")
        if not np.isfinite(self.length) or self.length <= 0:
            raise SolverInputError(f"grid.length: must be positive, got {self.length!r}")

    @property
    def h(self) -> float:
        return self.length / self.n

    def centres(self) -> np.ndarray:
        """1-D coordinates of cell centres (also the y of u-faces and the x of v-faces)."""
        return (np.arange(self.n) + 0.5) * self.h

    def faces(self) -> np.ndarray:
        """1-D coordinates of cell faces (the x of u-faces and the y of v-faces)."""
        return np.arange(self.n) * self.h

    def check_inside(self, points: np.ndarray, what: str) -> None:
        """Markers must lie in [0, L)^2: the kernels wrap periodically, so a point outside is a bug upstream."""
        points = np.asarray(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2:
            raise SolverInputError(f"{what}: points must have shape (n, 2), got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise SolverInputError(f"{what}: points contain NaN or infinity")
        bad = (points < 0.0) | (points >= self.length)
        if bad.any():
            k = int(np.flatnonzero(bad.any(axis=1))[0])
            raise SolverInputError(
                f"{what}: marker {k} at ({points[k, 0]:.6g}, {points[k, 1]:.6g}) lies outside the box [0, {self.length:g})^2"
            )
