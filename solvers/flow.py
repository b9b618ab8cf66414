"""Explicit part of the momentum equation on the MAC grid: advection, half the viscous term, fringe.

One fused Numba pass builds the right-hand side

    r = u^n + dt * ( -(a N^n - b N^{n-1}) + (nu/2) L u^n + lambda(x) (U_inf - u^n) )

for both velocity components, where N is the conservative advection flux divergence with
QUICK (third-order upwind-biased) face values, (a, b) = (3/2, 1/2) for Adams-Bashforth 2 and
(1, 0) on the first step, and L is the 5-point Laplacian whose other half is implicit (Crank-
Nicolson, in poisson.py). QUICK instead of central differences because the cell Reynolds
number reaches ~60 at Re = 1000 on d0/32, where central fluxes ring; its O(h^3) diffusion
leaves second-order convergence intact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._jit import njit

# fused multiply-add only: no reassociation, no NaN/inf assumptions (the blow-up check needs
# NaN to survive), so results stay deterministic; it speeds the advection pass up by ~30%
FMA = {"contract"}

from .errors import SolverInputError
from .grid import Grid


@njit(cache=True, inline="always", fastmath=FMA)
def _quick(vel, qm, q0, q1, q2):
    """Value on the face between q0 and q1, biased to the upstream side given the face velocity."""
    if vel > 0.0:
        return 0.75 * q0 + 0.375 * q1 - 0.125 * qm
    return 0.75 * q1 + 0.375 * q0 - 0.125 * q2


@njit(cache=True, inline="always", fastmath=FMA)
def _x_momentum(u, v, nold_u, ru, i, im, imm, ip, ipp, j, jm, jmm, jp, jpp, a, b, inv_h, dt, visc, lam, u_inf):
    """x-momentum at the x-face (i, j+1/2): uu fluxes at cell centres, uv fluxes at corners."""
    uc = u[i, j]
    adv = 0.5 * (uc + u[ip, j])
    f_e = adv * _quick(adv, u[im, j], uc, u[ip, j], u[ipp, j])
    adv = 0.5 * (u[im, j] + uc)
    f_w = adv * _quick(adv, u[imm, j], u[im, j], uc, u[ip, j])
    adv = 0.5 * (v[im, jp] + v[i, jp])
    f_n = adv * _quick(adv, u[i, jm], uc, u[i, jp], u[i, jpp])
    adv = 0.5 * (v[im, j] + v[i, j])
    f_s = adv * _quick(adv, u[i, jmm], u[i, jm], uc, u[i, jp])
    n_x = (f_e - f_w + f_n - f_s) * inv_h
    lap = u[ip, j] + u[im, j] + u[i, jp] + u[i, jm] - 4.0 * uc
    ru[i, j] = uc + dt * (-(a * n_x - b * nold_u[i, j]) + visc * lap + lam * (u_inf - uc))
    nold_u[i, j] = n_x


@njit(cache=True, inline="always", fastmath=FMA)
def _y_momentum(u, v, nold_v, rv, i, im, imm, ip, ipp, j, jm, jmm, jp, jpp, a, b, inv_h, dt, visc, lam, v_inf):
    """y-momentum at the y-face (i+1/2, j): vv fluxes at cell centres, vu fluxes at corners."""
    vc = v[i, j]
    adv = 0.5 * (vc + v[i, jp])
    g_n = adv * _quick(adv, v[i, jm], vc, v[i, jp], v[i, jpp])
    adv = 0.5 * (v[i, jm] + vc)
    g_s = adv * _quick(adv, v[i, jmm], v[i, jm], vc, v[i, jp])
    adv = 0.5 * (u[ip, jm] + u[ip, j])
    g_e = adv * _quick(adv, v[im, j], vc, v[ip, j], v[ipp, j])
    adv = 0.5 * (u[i, jm] + u[i, j])
    g_w = adv * _quick(adv, v[imm, j], v[im, j], vc, v[ip, j])
    n_y = (g_e - g_w + g_n - g_s) * inv_h
    lap = v[ip, j] + v[im, j] + v[i, jp] + v[i, jm] - 4.0 * vc
    rv[i, j] = vc + dt * (-(a * n_y - b * nold_v[i, j]) + visc * lap + lam * (v_inf - vc))
    nold_v[i, j] = n_y


@njit(cache=True, inline="always", fastmath=FMA)
def _track(top, c, j, q):
    """top[c, j] <- max(top[c, j], |q|), NaN kept once seen: the blow-up check rides on the pass that
    reads the field anyway, one running maximum per column so that the row still vectorises."""
    q = abs(q)
    if q > top[c, j] or q != q:
        top[c, j] = q


@njit(cache=True)
def _largest(top):
    """max over columns of top[c], NaN if any is NaN (numpy's max, which the check used to call)."""
    out = np.zeros(2)
    for c in range(2):
        m = 0.0
        for j in range(top.shape[1]):
            q = top[c, j]
            if q > m or q != q:
                m = q
            top[c, j] = 0.0
        out[c] = m
    return out[0], out[1]


@njit(cache=True, fastmath=FMA)
def _momentum_rhs_square(u, v, nold_u, nold_v, a, b, h, dt, nu, fringe_u, fringe_v, u_inf, v_inf, ru, rv, top):
    """momentum_rhs on an n x n grid, n a power of two.

    One pass per component, and within a row the two columns at each end (which wrap
    periodically) apart from the interior (plain indices): both halve the cost, because the
    compiler can then keep the stencil in registers and vectorise the interior.
    """
    n = u.shape[0]
    mask = n - 1  # n is a power of two, so & replaces the modulo in periodic indexing
    inv_h = 1.0 / h
    visc = 0.5 * nu / (h * h)
    for i in range(n):
        im, imm, ip, ipp = (i - 1) & mask, (i - 2) & mask, (i + 1) & mask, (i + 2) & mask
        for j in (0, 1, n - 2, n - 1):
            _x_momentum(u, v, nold_u, ru, i, im, imm, ip, ipp, j, (j - 1) & mask, (j - 2) & mask,
                        (j + 1) & mask, (j + 2) & mask, a, b, inv_h, dt, visc, fringe_u[i], u_inf)
            _track(top, 0, j, u[i, j])
        for j in range(2, n - 2):
            _x_momentum(u, v, nold_u, ru, i, im, imm, ip, ipp, j, j - 1, j - 2, j + 1, j + 2,
                        a, b, inv_h, dt, visc, fringe_u[i], u_inf)
            _track(top, 0, j, u[i, j])
    for i in range(n):
        im, imm, ip, ipp = (i - 1) & mask, (i - 2) & mask, (i + 1) & mask, (i + 2) & mask
        for j in (0, 1, n - 2, n - 1):
            _y_momentum(u, v, nold_v, rv, i, im, imm, ip, ipp, j, (j - 1) & mask, (j - 2) & mask,
                        (j + 1) & mask, (j + 2) & mask, a, b, inv_h, dt, visc, fringe_v[i], v_inf)
            _track(top, 1, j, v[i, j])
        for j in range(2, n - 2):
            _y_momentum(u, v, nold_v, rv, i, im, imm, ip, ipp, j, j - 1, j - 2, j + 1, j + 2,
                        a, b, inv_h, dt, visc, fringe_v[i], v_inf)
            _track(top, 1, j, v[i, j])


@njit(cache=True, fastmath=FMA)
def _momentum_rhs_box(u, v, nold_u, nold_v, a, b, h, dt, nu, fringe_u, fringe_v, u_inf, v_inf, ru, rv, top):
    """momentum_rhs on any nx x ny grid.

    The interior runs over k = j - 2 from 0: written as j in range(2, ny - 2) with ny the arrays'
    own row length, LLVM did not vectorise the row (its wraparound check on j - 2 survives) and the
    pass took 4-6 times longer than the square kernel's."""
    nx, ny = u.shape
    inv_h = 1.0 / h
    visc = 0.5 * nu / (h * h)
    # Python's % wraps negatives too, and on any count (a rectangle's sides need not be powers of
    # two); it runs only on the outer index and the four end columns, so its division is not felt
    for i in range(nx):
        im, imm, ip, ipp = (i - 1) % nx, (i - 2) % nx, (i + 1) % nx, (i + 2) % nx
        for j in (0, 1, ny - 2, ny - 1):
            _x_momentum(u, v, nold_u, ru, i, im, imm, ip, ipp, j, (j - 1) % ny, (j - 2) % ny,
                        (j + 1) % ny, (j + 2) % ny, a, b, inv_h, dt, visc, fringe_u[i], u_inf)
            _track(top, 0, j, u[i, j])
        for k in range(ny - 4):
            j = k + 2
            _x_momentum(u, v, nold_u, ru, i, im, imm, ip, ipp, j, j - 1, j - 2, j + 1, j + 2,
                        a, b, inv_h, dt, visc, fringe_u[i], u_inf)
            _track(top, 0, j, u[i, j])
    for i in range(nx):
        im, imm, ip, ipp = (i - 1) % nx, (i - 2) % nx, (i + 1) % nx, (i + 2) % nx
        for j in (0, 1, ny - 2, ny - 1):
            _y_momentum(u, v, nold_v, rv, i, im, imm, ip, ipp, j, (j - 1) % ny, (j - 2) % ny,
                        (j + 1) % ny, (j + 2) % ny, a, b, inv_h, dt, visc, fringe_v[i], v_inf)
            _track(top, 1, j, v[i, j])
        for k in range(ny - 4):
            j = k + 2
            _y_momentum(u, v, nold_v, rv, i, im, imm, ip, ipp, j, j - 1, j - 2, j + 1, j + 2,
                        a, b, inv_h, dt, visc, fringe_v[i], v_inf)
            _track(top, 1, j, v[i, j])


def momentum_rhs(u, v, nold_u, nold_v, a, b, h, dt, nu, fringe_u, fringe_v, u_inf, v_inf, ru, rv,
                 top=None) -> tuple[float, float]:
    """Fill ru, rv with the explicit right-hand side; overwrite nold_* with N^n. Returns max |u^n| and
    max |v^n| (NaN where the field holds one), for the blow-up check; `top` is a (2, ny) work array
    of zeros, left zero (None: made here).

    One pass per component, and within a row the two columns at each end (which wrap
    periodically) apart from the interior (plain indices): both halve the cost, because the
    compiler can then keep the stencil in registers and vectorise the interior.

    Square power-of-two grids keep their own kernel: the general one (any counts, modulo
    indexing) compiles to other instructions, and the fused multiply-adds LLVM then picks round
    the last bit differently, which would move every pinned square trajectory.
    """
    nx, ny = u.shape
    if top is None:
        top = np.zeros((2, ny))
    if nx == ny and not nx & (nx - 1):
        _momentum_rhs_square(u, v, nold_u, nold_v, a, b, h, dt, nu, fringe_u, fringe_v, u_inf, v_inf, ru, rv, top)
    else:
        _momentum_rhs_box(u, v, nold_u, nold_v, a, b, h, dt, nu, fringe_u, fringe_v, u_inf, v_inf, ru, rv, top)
    return _largest(top)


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
        if not (0.0 <= self.x0 < self.x1 <= grid.lx):
            raise SolverInputError(f"fringe: need 0 <= x0 < x1 <= {grid.lx:g}, got ({self.x0:g}, {self.x1:g})")
        if not (0.0 < self.rate * dt <= 1.0):
            raise SolverInputError(f"fringe.rate: rate * dt must lie in (0, 1], got {self.rate * dt:g}")
        return self._profile(grid.faces(0)), self._profile(grid.centres(0))

    def _profile(self, x: np.ndarray) -> np.ndarray:
        # smooth bump: sin^2 ramps over the first and last quarter of the strip, flat in between
        s = np.clip((x - self.x0) / (self.x1 - self.x0), 0.0, 1.0)
        ramp = np.minimum(1.0, np.minimum(s, 1.0 - s) * 4.0)
        return self.rate * np.sin(0.5 * np.pi * ramp) ** 2
