"""Explicit part of the momentum equation on the MAC grid: advection, half the viscous term, fringe.

One fused Numba pass builds the right-hand side

    r = u^n + dt * ( -(a N^n - b N^{n-1}) + (nu/2) L u^n + lambda(x) (U_inf - u^n) )

for both velocity components, where N is the conservative advection flux divergence with
QUICK (third-order upwind-biased) face values, (a, b) = (3/2, 1/2) for Adams-Bashforth 2 and
(1, 0) on the first step, and L is the 5-point Laplacian whose other half is implicit (Crank-
Nicolson, in poisson.py). QUICK instead of central differences because the cell Reynolds
number reaches ~60 at Re = 1000 on d0/32, where central fluxes ring; its O(h^3) diffusion
leaves second-order convergence intact. The same pass returns max|u| and max|v| so the
blow-up check costs nothing extra.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .errors import SolverInputError
from .grid import Grid


@njit(cache=True, inline="always")
def _quick(vel, qm, q0, q1, q2):
    """Value on the face between q0 and q1, biased to the upstream side given the face velocity."""
    if vel > 0.0:
        return 0.75 * q0 + 0.375 * q1 - 0.125 * qm
    return 0.75 * q1 + 0.375 * q0 - 0.125 * q2


# The four QUICK fluxes, each named by (momentum component, flux direction) and located where
# the MAC grid puts it: uu and vv at cell centres, uv and vu at cell corners (i h, j h).
@njit(cache=True, inline="always")
def _flux_uu(u, i, j, im, ip, ipp):
    adv = 0.5 * (u[i, j] + u[ip, j])
    return adv * _quick(adv, u[im, j], u[i, j], u[ip, j], u[ipp, j])


@njit(cache=True, inline="always")
def _flux_uv(u, v, i, j, im, jmm, jm, jp):
    adv = 0.5 * (v[im, j] + v[i, j])
    return adv * _quick(adv, u[i, jmm], u[i, jm], u[i, j], u[i, jp])


@njit(cache=True, inline="always")
def _flux_vv(v, i, j, jm, jp, jpp):
    adv = 0.5 * (v[i, j] + v[i, jp])
    return adv * _quick(adv, v[i, jm], v[i, j], v[i, jp], v[i, jpp])


@njit(cache=True, inline="always")
def _flux_vu(u, v, i, j, imm, im, ip, jm):
    adv = 0.5 * (u[i, jm] + u[i, j])
    return adv * _quick(adv, v[imm, j], v[im, j], v[i, j], v[ip, j])


@njit(cache=True)
def momentum_rhs(u, v, nold_u, nold_v, a, b, h, dt, nu, fringe_u, fringe_v, u_inf, v_inf, ru, rv):
    """Fill ru, rv with the explicit right-hand side; overwrite nold_* with N^n. Returns (max|u|, max|v|).

    Each flux is evaluated once: the west faces reuse the previous row's east faces and the
    south faces the previous point's north faces, which halves the work of the naive stencil.
    """
    n = u.shape[0]
    mask = n - 1  # n is a power of two, so & replaces the modulo in periodic indexing
    inv_h = 1.0 / h
    visc = 0.5 * nu / (h * h)
    umax = 0.0
    vmax = 0.0
    west_uu = np.empty(n)
    west_vu = np.empty(n)
    for j in range(n):
        jm = (j - 1) & mask
        west_uu[j] = _flux_uu(u, n - 1, j, n - 2, 0, 1)
        west_vu[j] = _flux_vu(u, v, 0, j, n - 2, n - 1, 1, jm)
    for i in range(n):
        im = (i - 1) & mask
        imm = (i - 2) & mask
        ip = (i + 1) & mask
        ipp = (i + 2) & mask
        lam_u = fringe_u[i]
        lam_v = fringe_v[i]
        south_uv = _flux_uv(u, v, i, 0, im, n - 2, n - 1, 1)
        south_vv = _flux_vv(v, i, n - 1, n - 2, 0, 1)
        for j in range(n):
            jm = (j - 1) & mask
            jp = (j + 1) & mask
            jpp = (j + 2) & mask
            uc = u[i, j]
            vc = v[i, j]

            # x-momentum at the x-face (i, j+1/2)
            f_e = _flux_uu(u, i, j, im, ip, ipp)
            f_n = _flux_uv(u, v, i, jp, im, jm, j, jpp)
            nu_x = (f_e - west_uu[j] + f_n - south_uv) * inv_h
            west_uu[j] = f_e
            south_uv = f_n
            lap = u[ip, j] + u[im, j] + u[i, jp] + u[i, jm] - 4.0 * uc
            ru[i, j] = uc + dt * (-(a * nu_x - b * nold_u[i, j]) + visc * lap + lam_u * (u_inf - uc))
            nold_u[i, j] = nu_x

            # y-momentum at the y-face (i+1/2, j)
            g_n = _flux_vv(v, i, j, jm, jp, jpp)
            g_e = _flux_vu(u, v, ip, j, im, i, ipp, jm)
            nu_y = (g_e - west_vu[j] + g_n - south_vv) * inv_h
            west_vu[j] = g_e
            south_vv = g_n
            lap = v[ip, j] + v[im, j] + v[i, jp] + v[i, jm] - 4.0 * vc
            rv[i, j] = vc + dt * (-(a * nu_y - b * nold_v[i, j]) + visc * lap + lam_v * (v_inf - vc))
            nold_v[i, j] = nu_y

            # NaN-propagating maxima: a NaN makes the comparison true once and then sticks
            au = abs(uc)
            if au > umax or au != au:
                umax = au
            av = abs(vc)
            if av > vmax or av != av:
                vmax = av
    return umax, vmax


@dataclass(frozen=True)
class Fringe:
    """A strip x0 <= x <= x1 that relaxes the flow to (U, V) at a rate ramping smoothly up to `rate`.

    A periodic box recycles the wake; the strip restores the free stream before it re-enters.
    Explicit forcing is stable for rate * dt < 2; we ask for <= 1 so it never overshoots.
    """

    x0: float
    x1: float
    velocity: tuple[float, float]
    rate: float

    def profiles(self, grid: Grid, dt: float) -> tuple[np.ndarray, np.ndarray]:
        if not (0.0 <= self.x0 < self.x1 <= grid.length):
            raise SolverInputError(f"fringe: need 0 <= x0 < x1 <= {grid.length:g}, got ({self.x0:g}, {self.x1:g})")
        if not (0.0 < self.rate * dt <= 1.0):
            raise SolverInputError(f"fringe.rate: rate * dt must lie in (0, 1], got {self.rate * dt:g}")
        return self._profile(grid.faces()), self._profile(grid.centres())

    def _profile(self, x: np.ndarray) -> np.ndarray:
        # smooth bump: sin^2 ramps over the first and last quarter of the strip, flat in between
        s = np.clip((x - self.x0) / (self.x1 - self.x0), 0.0, 1.0)
        ramp = np.minimum(1.0, np.minimum(s, 1.0 - s) * 4.0)
        return self.rate * np.sin(0.5 * np.pi * ramp) ** 2
