"""The uniform periodic staggered (MAC) grid that every other solver piece lives on.

Layout, with square cells of side h = Lx / nx = Ly / ny and indices i (x) and j (y), arrays
shaped (nx, ny) as [i, j]:
    u[i, j] at (i h,       (j + 1/2) h)   x-faces
    v[i, j] at ((i + 1/2) h, j h)         y-faces
    p[i, j] at ((i + 1/2) h, (j + 1/2) h) cell centres
A staggered grid keeps the discrete divergence of the projected velocity exactly zero and
has no checkerboard pressure mode, which is what keeps volume inside a membrane.

The box may be a rectangle (nx != ny) so that the fluid fills only the part of a world the
swimmer can reach; cells stay square, because the delta kernel, the QUICK fluxes and the
marker spacing h/2 all assume one h. Counts must factor into 2, 3, 5 and 7 (FFTW's fast
codelets); larger prime factors make the FFT several times slower per cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SolverInputError

FFT_PRIMES = (2, 3, 5, 7)


def fft_friendly(n: int) -> bool:
    """n = 2^a 3^b 5^c 7^d."""
    n = int(n)
    if n < 1:
        return False
    for p in FFT_PRIMES:
        while n % p == 0:
            n //= p
    return n == 1


def next_fft_friendly(n: int) -> int:
    """The smallest 2^a 3^b 5^c 7^d count >= n."""
    n = max(int(np.ceil(n)), 1)
    while not fft_friendly(n):
        n += 1
    return n


@dataclass(frozen=True)
class Grid:
    """`n` cells of side length / n along x; `ny` cells along y (default n, a square box).

    `n` and `length` keep their meaning from the square grid (the x count and the x side) so that
    every square caller is unchanged; rectangular code should read nx, ny, lx, ly, shape."""

    n: int
    length: float
    ny: int | None = None

    def __post_init__(self) -> None:
        if self.ny is None:
            object.__setattr__(self, "ny", self.n)
        for name, count in (("grid.n", self.n), ("grid.ny", self.ny)):
            if not isinstance(count, (int, np.integer)) or count < 8:
                raise SolverInputError(f"{name}: must be an integer >= 8, got {count!r}")
            if not fft_friendly(count):
                raise SolverInputError(f"{name}: must factor into 2, 3, 5 and 7 for the FFT solver "
                                       f"(for example {next_fft_friendly(count)}), got {count}")
        if not np.isfinite(self.length) or self.length <= 0:
            raise SolverInputError(f"grid.length: must be positive, got {self.length!r}")

    @classmethod
    def box(cls, nx: int, ny: int, h: float) -> Grid:
        """A rectangle of nx x ny square cells of side h."""
        return cls(int(nx), float(nx * h), int(ny))

    @property
    def nx(self) -> int:
        return self.n

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n, self.ny)

    @property
    def h(self) -> float:
        return self.length / self.n

    @property
    def lx(self) -> float:
        return self.length

    @property
    def ly(self) -> float:
        # exactly length on a square grid, so square callers see the very same float
        return self.length if self.ny == self.n else self.ny * self.h

    @property
    def lengths(self) -> tuple[float, float]:
        return (self.lx, self.ly)

    @property
    def square(self) -> bool:
        return self.ny == self.n

    def centres(self, axis: int = 0) -> np.ndarray:
        """1-D coordinates of cell centres along an axis (also the y of u-faces and the x of v-faces)."""
        return (np.arange(self.shape[axis]) + 0.5) * self.h

    def faces(self, axis: int = 0) -> np.ndarray:
        """1-D coordinates of cell faces along an axis (the x of u-faces and the y of v-faces)."""
        return np.arange(self.shape[axis]) * self.h

    def check_inside(self, points: np.ndarray, what: str) -> None:
        """Markers must lie in [0, Lx) x [0, Ly): the kernels wrap periodically, so a point outside is a bug upstream."""
        points = np.asarray(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2:
            raise SolverInputError(f"{what}: points must have shape (n, 2), got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise SolverInputError(f"{what}: points contain NaN or infinity")
        bad = (points < 0.0) | (points >= np.array(self.lengths))
        if bad.any():
            k = int(np.flatnonzero(bad.any(axis=1))[0])
            where = f"[0, {self.lx:g})^2" if self.square else f"[0, {self.lx:g}) x [0, {self.ly:g})"
            raise SolverInputError(
                f"{what}: marker {k} at ({points[k, 0]:.6g}, {points[k, 1]:.6g}) lies outside the box {where}"
            )
