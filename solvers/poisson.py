"""FFT pressure projection with Crank-Nicolson viscosity, exact for the MAC grid's discrete operators.

On a periodic grid the staggered difference operators are diagonal in Fourier space, so one
forward and one inverse real FFT per velocity component solve both the implicit viscous
Helmholtz problem and the pressure Poisson equation to round-off: no iterations, no
tolerance. FFTW plans are made once per simulation; their algorithm depends only on the
shape and alignment, so two processes on one machine produce the same bits (MEASURE may
pick other codelets run to run and break bit-for-bit resume; it was not faster here).
"""

from __future__ import annotations

import numpy as np

from ._fftw import pyfftw
from ._jit import njit

# fused multiply-add only: no reassociation, no NaN/inf assumptions (the blow-up check needs
# NaN to survive), so results stay deterministic; it speeds the advection pass up by ~30%
FMA = {"contract"}

from . import plans
from .grid import Grid


@njit(cache=True, fastmath=FMA)
def _project(su, sv, dx_re, dx_im, dy_re, dy_im, inv_lap, helm, phi_hat, accumulate):
    """In place: (su, sv) <- P H (su, sv) (viscous solve, then projection); phi_hat <- the potential
    (or phi_hat += it, for a second solve whose field is added to the first).

    `su`, `sv` (the two components' spectra) and `phi_hat` are contiguous float views (nx, ny, 2) of
    the complex arrays (a strided pair of components cost Numba three times more): spelled-out real
    arithmetic runs 1.4x faster than Numba's complex type, which guards every product
    against infinities.
    """
    nx, ny = inv_lap.shape
    for i in range(nx):
        xr = dx_re[i]
        xi = dx_im[i]
        for j in range(ny):
            yr = dy_re[j]
            yi = dy_im[j]
            hf = helm[i, j]
            ar = su[i, j, 0] * hf
            ai = su[i, j, 1] * hf
            br = sv[i, j, 0] * hf
            bi = sv[i, j, 1] * hf
            il = inv_lap[i, j]
            # phi = (D . a) / lap, then a <- a - G phi with G = -conj(D) on the MAC grid
            pr = (xr * ar - xi * ai + yr * br - yi * bi) * il
            pi = (xr * ai + xi * ar + yr * bi + yi * br) * il
            su[i, j, 0] = ar + xr * pr + xi * pi
            su[i, j, 1] = ai + xr * pi - xi * pr
            sv[i, j, 0] = br + yr * pr + yi * pi
            sv[i, j, 1] = bi + yr * pi - yi * pr
            if accumulate:
                phi_hat[i, j, 0] += pr
                phi_hat[i, j, 1] += pi
            else:
                phi_hat[i, j, 0] = pr
                phi_hat[i, j, 1] = pi


def _two_aligned(shape: tuple[int, int], dtype) -> np.ndarray:
    """A (2, nx, ny) array whose two components each start on a 64-byte boundary, so that FFTW's
    SIMD codelets serve both (a component starting mid-line would be planned unaligned)."""
    size = np.dtype(dtype).itemsize
    count = shape[0] * shape[1]
    step = -(-count * size // 64) * 64 // size
    flat = pyfftw.empty_aligned(step + count, dtype=dtype, n=64)
    return np.lib.stride_tricks.as_strided(flat, (2, *shape), (step * size, shape[1] * size, size))


class Projector:
    """Solves (I - dt nu/2 L) u* = r, then u = u* - grad phi with div u = 0, in one FFT pair per component."""

    def __init__(self, grid: Grid, nu: float, dt: float, threads: int = 1, effort: str = "measure",
                 wisdom: tuple[bytes, ...] | None = None) -> None:
        nx, ny = grid.shape
        h = grid.h
        self.grid = grid
        flag = plans.flag(effort)
        estimate = flag == "FFTW_ESTIMATE"
        if estimate:
            # FFTW's estimate alone, no machine's timings: FFTW would plan from any wisdom it holds,
            # so the process's wisdom is set aside for the planning and given back after it
            held = pyfftw.export_wisdom()
            pyfftw.forget_wisdom()
        elif wisdom is not None:
            pyfftw.import_wisdom(wisdom)
        else:
            plans.load_cached()
        before = pyfftw.export_wisdom()
        # two velocity buffers: the right-hand side is built from one into the other, so the
        # step never copies a field; each buffer has its own plans. On a power-of-two square one
        # plan transforms both components at once; on other grids FFTW's batched 2D plans ran 2.5
        # times slower per component than a plan of one component (375 x 480: 3.0 against 1.2 ms
        # forward), so each component has its own, with the same bits on this machine
        self.batched = nx == ny and not nx & (nx - 1)
        nyh = ny // 2 + 1
        if self.batched:
            self.fields = [pyfftw.empty_aligned((2, nx, ny), dtype="float64") for _ in range(2)]
            self.spectrum = pyfftw.empty_aligned((2, nx, nyh), dtype="complex128")
            self._forward = [
                [pyfftw.FFTW(f, self.spectrum, axes=(1, 2), flags=(flag,), threads=threads)] for f in self.fields
            ]
            self._backward = [
                [pyfftw.FFTW(self.spectrum, f, axes=(1, 2), direction="FFTW_BACKWARD",
                             flags=(flag, "FFTW_DESTROY_INPUT"), threads=threads)]
                for f in self.fields
            ]
        else:
            self.fields = [_two_aligned((nx, ny), np.float64) for _ in range(2)]
            self.spectrum = _two_aligned((nx, nyh), np.complex128)
            self._forward = [
                [pyfftw.FFTW(f[c], self.spectrum[c], axes=(0, 1), flags=(flag,), threads=threads) for c in range(2)]
                for f in self.fields
            ]
            self._backward = [
                [pyfftw.FFTW(self.spectrum[c], f[c], axes=(0, 1), direction="FFTW_BACKWARD",
                             flags=(flag, "FFTW_DESTROY_INPUT"), threads=threads) for c in range(2)]
                for f in self.fields
            ]
        # each component's spectrum as floats (nx, ny // 2 + 1, 2) for _project: views, never copies
        self._spectrum_floats = tuple(c.view(np.float64).reshape(nx, nyh, 2) for c in self.spectrum)
        assert all(np.shares_memory(f, self.spectrum) for f in self._spectrum_floats)
        # the pressure transform reads the potential in place: the step's next solve writes it anew,
        # so it may be destroyed (a multi-dimensional c2r transform cannot keep its input), and a copy
        # of it cost a third of the transform
        self.phi_hat = pyfftw.empty_aligned((nx, ny // 2 + 1), dtype="complex128")
        self._p_out = pyfftw.empty_aligned((nx, ny), dtype="float64")
        self._pressure = pyfftw.FFTW(
            self.phi_hat, self._p_out, axes=(0, 1), direction="FFTW_BACKWARD",
            flags=(flag, "FFTW_DESTROY_INPUT"), threads=threads,
        )
        for f in self.fields:
            f[:] = 0.0  # MEASURE planning scribbles on the arrays
        self.phi_hat[:] = 0.0
        self._pressure_ready = False
        self.wisdom = pyfftw.export_wisdom()
        if estimate:
            pyfftw.forget_wisdom()
            pyfftw.import_wisdom(held)
        elif wisdom is None and self.wisdom != before:
            plans.store_cached()

        # k h per axis: x is the full complex axis, y the halved real one; with nx != ny the two
        # sets of wavenumbers differ, and swapping them would be exact only on squares
        theta_x = 2.0 * np.pi * np.fft.fftfreq(nx)
        theta_y = 2.0 * np.pi * np.fft.rfftfreq(ny)
        dx_sym = (np.exp(1j * theta_x) - 1.0) / h  # forward difference: faces -> centres
        dy_sym = (np.exp(1j * theta_y) - 1.0) / h
        self._symbols = (dx_sym.real.copy(), dx_sym.imag.copy(), dy_sym.real.copy(), dy_sym.imag.copy())
        lap = -(4.0 / h**2) * (np.sin(theta_x / 2)[:, None] ** 2 + np.sin(theta_y / 2)[None, :] ** 2)
        with np.errstate(divide="ignore"):
            self.inv_lap = np.where(lap != 0.0, 1.0 / lap, 0.0)  # the mean mode carries no pressure
        # the 1/(nx ny) of the unnormalised inverse FFT is folded into the Helmholtz factor
        self.helm = 1.0 / (1.0 - 0.5 * dt * nu * lap) / (nx * ny)
        self._no_viscosity = np.full_like(lap, 1.0 / (nx * ny))
        self.dt = dt

    def solve(self, buffer: int, viscous: bool = True, accumulate: bool = False) -> None:
        """Project fields[buffer] (holding r on entry) in place: on exit it holds u^{n+1}.
        accumulate adds this solve's potential to the last one's (a correction to be added)."""
        for plan in self._forward[buffer]:
            plan.execute()
        helm = self.helm if viscous else self._no_viscosity
        _project(*self._spectrum_floats, *self._symbols, self.inv_lap, helm,
                 self.phi_hat.view(np.float64).reshape(*self.phi_hat.shape, 2), accumulate)
        for plan in self._backward[buffer]:
            plan.execute()
        self._pressure_ready = False

    def pressure(self, rho: float) -> np.ndarray:
        """Cell-centred pressure of the last solve (zero box mean), p = rho phi / dt: a read-only
        view of a buffer that the next call overwrites (copy it to keep it). Sensors sample it
        every few steps, and a new nx x ny array each time cost as much as the inverse FFT. The
        transform consumes the potential, so a second call before the next solve returns the first's."""
        if not self._pressure_ready:
            self._pressure.execute()
            np.multiply(self._p_out, rho / self.dt, out=self._p_out)
            self._pressure_ready = True
        view = self._p_out.view()
        view.flags.writeable = False
        return view
