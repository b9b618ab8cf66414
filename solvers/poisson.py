"""FFT pressure projection with Crank-Nicolson viscosity, exact for the MAC grid's discrete operators.

On a periodic grid the staggered difference operators are diagonal in Fourier space, so one
forward and one inverse real FFT per velocity component solve both the implicit viscous
Helmholtz problem and the pressure Poisson equation to round-off: no iterations, no
tolerance. FFTW plans are made once with FFTW_ESTIMATE, whose choice depends only on the
shape and alignment, so two processes on one machine produce the same bits (MEASURE may
pick other codelets run to run and break bit-for-bit resume; it was not faster here).
"""

from __future__ import annotations

import numpy as np
import pyfftw
from numba import njit

from .grid import Grid


@njit(cache=True)
def _project(rhat, dx_sym, dy_sym, inv_lap, helm, phi_hat):
    """In place: rhat <- P H rhat (viscous solve, then projection); phi_hat <- the potential."""
    nx, ny = inv_lap.shape
    for i in range(nx):
        dxs = dx_sym[i]
        gx = dxs.conjugate()  # the MAC gradient is -conj(D); the sign is folded into the update
        for j in range(ny):
            dys = dy_sym[j]
            hfac = helm[i, j]
            a = rhat[0, i, j] * hfac
            b = rhat[1, i, j] * hfac
            phi = (dxs * a + dys * b) * inv_lap[i, j]
            rhat[0, i, j] = a + gx * phi
            rhat[1, i, j] = b + dys.conjugate() * phi
            phi_hat[i, j] = phi


class Projector:
    """Solves (I - dt nu/2 L) u* = r, then u = u* - grad phi with div u = 0, in one FFT pair per component."""


    def __init__(self, grid: Grid, nu: float, dt: float, threads: int = 1) -> None:
        n, h = grid.n, grid.h
        self.grid = grid
        # two velocity buffers: the right-hand side is built from one into the other, so the
        # step never copies a field; each buffer has its own pair of plans
        self.fields = [pyfftw.empty_aligned((2, n, n), dtype="float64") for _ in range(2)]
        for f in self.fields:
            f[:] = 0.0
        self.spectrum = pyfftw.empty_aligned((2, n, n // 2 + 1), dtype="complex128")
        self._forward = [
            pyfftw.FFTW(f, self.spectrum, axes=(1, 2), flags=("FFTW_ESTIMATE",), threads=threads) for f in self.fields
        ]
        self._backward = [
            pyfftw.FFTW(self.spectrum, f, axes=(1, 2), direction="FFTW_BACKWARD",
                        flags=("FFTW_ESTIMATE", "FFTW_DESTROY_INPUT"), threads=threads)
            for f in self.fields
        ]
        self.phi_hat = np.zeros((n, n // 2 + 1), dtype=np.complex128)
        self._p_in = pyfftw.empty_aligned((n, n // 2 + 1), dtype="complex128")
        self._p_out = pyfftw.empty_aligned((n, n), dtype="float64")
        self._pressure = pyfftw.FFTW(
            self._p_in, self._p_out, axes=(0, 1), direction="FFTW_BACKWARD",
            flags=("FFTW_ESTIMATE", "FFTW_DESTROY_INPUT"), threads=threads,
        )

        theta_x = 2.0 * np.pi * np.fft.fftfreq(n)  # k h for the full axis
        theta_y = 2.0 * np.pi * np.fft.rfftfreq(n)
        self.dx_sym = (np.exp(1j * theta_x) - 1.0) / h  # forward difference: faces -> centres
        self.dy_sym = (np.exp(1j * theta_y) - 1.0) / h
        lap = -(4.0 / h**2) * (np.sin(theta_x / 2)[:, None] ** 2 + np.sin(theta_y / 2)[None, :] ** 2)
        with np.errstate(divide="ignore"):
            self.inv_lap = np.where(lap != 0.0, 1.0 / lap, 0.0)  # the mean mode carries no pressure
        # the 1/n^2 of the unnormalised inverse FFT is folded into the Helmholtz factor
        self.helm = 1.0 / (1.0 - 0.5 * dt * nu * lap) / (n * n)
        self._no_viscosity = np.full_like(lap, 1.0 / (n * n))
        self.dt = dt

    def solve(self, buffer: int, viscous: bool = True) -> None:
        """Project fields[buffer] (holding r on entry) in place: on exit it holds u^{n+1}."""
        self._forward[buffer].execute()
        helm = self.helm if viscous else self._no_viscosity
        _project(self.spectrum, self.dx_sym, self.dy_sym, self.inv_lap, helm, self.phi_hat)
        self._backward[buffer].execute()

    def pressure(self, rho: float) -> np.ndarray:
        """Cell-centred pressure of the last solve (zero box mean), p = rho phi / dt."""
        self._p_in[:] = self.phi_hat
        self._pressure.execute()
        return self._p_out * (rho / self.dt)
