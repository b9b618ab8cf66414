"""Implicit elastic coupling: the elastic force at the end of the step, for stiff bodies at large dt.

Explicit coupling spreads F(X^n) and moves the markers with the new velocity. A bending mode
of wavelength lambda then oscillates against the fluid's added mass, and the step is stable
only while dt^2 EI k^5 / rho stays below a constant: dt ~ h^2.5 (5e-4 on d0/32, 5e-5 on
d0/64 for the bell). The implicit step solves the fluid first without the elastic force
(loads and walls only), which gives the markers' velocity U_0, then takes the elastic force
at the predicted end of the step,

    dX = dt (U_0 + M F),   F = F(X^n) - H dX   =>   (I + dt M H) dX = dt (U_0 + M F(X^n)),

and gives F to the fluid through a second projection, so the markers still move exactly with
the fluid. H is the Gauss-Newton stiffness (the sum of k g g^T over springs and hinges, g the
gradient of a length or an angle: positive semi-definite, no net force or torque) and M a
mobility. The true mobility dt/rho J P A^-1 S is bounded above by dt/rho J S, the spread
kernels' Gram matrix, because the projection and the viscous solve only take energy out.
With that bound every mode's update factor lies in [0, 1): stiff modes are over-damped a
little, soft ones are as explicit. The kernels reach 4 cells, so for markers numbered along a
curve (the bell) the system is banded: 25 sub- and super-diagonals out of 162 unknowns on
d0/16. LAPACK's banded solve (gbsv: partial pivoting, as the dense one) then costs about 0.1 ms
instead of 0.5 ms; a body whose numbering gives no narrow band falls back to the dense O(n^3) solve. The
whole elastic force must go through this prediction:
correcting an explicitly spread F(X^n) by the same formula leaves (true - estimated mobility)
times the full stiffness in the step, which grew 1.5-fold per step on the d0/32 bell.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack
from threadpoolctl import ThreadpoolController

from ._jit import njit
from .delta import _phi, _weights

# the dense solve is a few hundred unknowns: one BLAS thread does it as fast as two, and a
# multithreaded BLAS in two processes on two cores made every step five times slower
_BLAS = ThreadpoolController()


@njit(cache=True, inline="always")
def _overlap(base, w_a, s_b):
    """sum over lattice nodes g of phi(s_a - g) phi(s_b - g), given s_a's stencil (base, w_a)."""
    acc = 0.0
    for m in range(4):
        acc += w_a[m] * _phi(s_b - (base + m))
    return acc


@njit(cache=True)
def gram(points, h, lx, ly, out_u, out_v, rows):
    """(J S)_ij per velocity component on the MAC grid, in 1/h^2 units of force -> velocity; rows[j] is
    the range [first, last + 1) of the rows i where column j can be nonzero. The box is lx x ly:
    each axis has its own period."""
    n = points.shape[0]
    inv_h = 1.0 / h
    cells_x = lx * inv_h
    cells_y = ly * inv_h
    half_x = 0.5 * cells_x
    half_y = 0.5 * cells_y
    out_u[:] = 0.0
    out_v[:] = 0.0
    for j in range(n):
        rows[j, 0] = n
        rows[j, 1] = 0
    wx = np.empty(4)  # marker i's weights: x and y on their own lattice, and half a cell off
    wxh = np.empty(4)
    wy = np.empty(4)
    wyh = np.empty(4)
    for i in range(n):
        xi = points[i, 0] * inv_h
        yi = points[i, 1] * inv_h
        bx = _weights(xi, wx)
        bxh = _weights(xi - 0.5, wxh)
        by = _weights(yi, wy)
        byh = _weights(yi - 0.5, wyh)
        for j in range(n):
            dx = points[j, 0] * inv_h - xi
            dy = points[j, 1] * inv_h - yi
            # the nearest periodic image; inside half a box the shift is exactly zero, and the
            # division it costs was the largest part of this loop
            if abs(dx) >= half_x:
                dx -= cells_x * np.floor(dx / cells_x + 0.5)
            if abs(dy) >= half_y:
                dy -= cells_y * np.floor(dy / cells_y + 0.5)
            if abs(dx) >= 4.0 or abs(dy) >= 4.0:
                continue
            rows[j, 0] = min(rows[j, 0], i)
            rows[j, 1] = max(rows[j, 1], i + 1)
            # u lives at (i, j + 1/2), v at (i + 1/2, j)
            out_u[i, j] = _overlap(bx, wx, xi + dx) * _overlap(byh, wyh, yi - 0.5 + dy) * inv_h * inv_h
            out_v[i, j] = _overlap(bxh, wxh, xi - 0.5 + dx) * _overlap(by, wy, yi + dy) * inv_h * inv_h


@njit(cache=True)
def _terms(x, springs, k_spring, hinges, k_hinge, idx, grad, stiff):
    """Each spring and hinge as (markers, gradient of its length or angle, stiffness)."""
    t = 0
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        dx = x[b, 0] - x[a, 0]
        dy = x[b, 1] - x[a, 1]
        length = np.sqrt(dx * dx + dy * dy)
        idx[t, 0], idx[t, 1], idx[t, 2] = a, b, -1
        grad[t, 0, 0], grad[t, 0, 1] = -dx / length, -dy / length
        grad[t, 1, 0], grad[t, 1, 1] = dx / length, dy / length
        stiff[t] = k_spring[s]
        t += 1
    for q in range(hinges.shape[0]):
        a, b, c = hinges[q, 0], hinges[q, 1], hinges[q, 2]
        e1x = x[b, 0] - x[a, 0]
        e1y = x[b, 1] - x[a, 1]
        e2x = x[c, 0] - x[b, 0]
        e2y = x[c, 1] - x[b, 1]
        l1 = e1x * e1x + e1y * e1y
        l2 = e2x * e2x + e2y * e2y
        idx[t, 0], idx[t, 1], idx[t, 2] = a, c, b
        grad[t, 0, 0], grad[t, 0, 1] = -e1y / l1, e1x / l1
        grad[t, 1, 0], grad[t, 1, 1] = -e2y / l2, e2x / l2
        grad[t, 2, 0] = -(grad[t, 0, 0] + grad[t, 1, 0])
        grad[t, 2, 1] = -(grad[t, 0, 1] + grad[t, 1, 1])
        stiff[t] = k_hinge[q]
        t += 1


@njit(cache=True)
def _system(m_u, m_v, rows, idx, grad, stiff, dt, out):
    """out = I + dt M H, with H = sum_t k_t g_t g_t^T; rows and columns are (marker, component).
    Returns the numbers of sub- and super-diagonals that hold nonzeros. Only the rows where M's
    columns are nonzero are visited: the skipped terms are exact zeros."""
    n = m_u.shape[0]
    out[:] = 0.0
    for r in range(2 * n):
        out[r, r] = 1.0
    lower = 0
    upper = 0
    mg = np.zeros(2 * n)
    for t in range(stiff.shape[0]):
        first = n
        last = 0
        for p in range(3):
            k = idx[t, p]
            if k >= 0:
                first = min(first, rows[k, 0])
                last = max(last, rows[k, 1])
        for i in range(first, last):
            mg[2 * i] = 0.0
            mg[2 * i + 1] = 0.0
        for p in range(3):
            k = idx[t, p]
            if k < 0:
                continue
            gx = grad[t, p, 0]
            gy = grad[t, p, 1]
            for i in range(rows[k, 0], rows[k, 1]):
                mg[2 * i] += m_u[i, k] * gx
                mg[2 * i + 1] += m_v[i, k] * gy
        scale = dt * stiff[t]
        for p in range(3):
            k = idx[t, p]
            if k < 0:
                continue
            gx = grad[t, p, 0] * scale
            gy = grad[t, p, 1] * scale
            for r in range(2 * first, 2 * last):
                if mg[r] != 0.0:
                    out[r, 2 * k] += mg[r] * gx
                    out[r, 2 * k + 1] += mg[r] * gy
                    lower = max(lower, r - 2 * k)
                    upper = max(upper, 2 * k + 1 - r)
    return lower, upper


@njit(cache=True)
def _banded(a, lower, upper, out):
    """LAPACK gbsv's band storage of the square matrix a: out[lower + upper + i - j, j] = a[i, j], the
    first `lower` rows left for the fill-in of pivoting."""
    m = a.shape[0]
    out[:] = 0.0
    for j in range(m):
        for i in range(max(0, j - upper), min(m, j + lower + 1)):
            out[lower + upper + i - j, j] = a[i, j]


@njit(cache=True)
def _minus_h(idx, grad, stiff, dx, out):
    """out = -H dx: the linearised elastic force change for the displacement dx."""
    out[:] = 0.0
    for t in range(stiff.shape[0]):
        proj = 0.0
        for p in range(3):
            k = idx[t, p]
            if k >= 0:
                proj += grad[t, p, 0] * dx[k, 0] + grad[t, p, 1] * dx[k, 1]
        f = -stiff[t] * proj
        for p in range(3):
            k = idx[t, p]
            if k >= 0:
                out[k, 0] += f * grad[t, p, 0]
                out[k, 1] += f * grad[t, p, 1]


def implicit_elastic_force(body, elastic: np.ndarray, velocity: np.ndarray, h: float, length, dt: float,
                           rho: float) -> np.ndarray:
    """F(X^n) - H dX for one body, given its elastic force F(X^n) and its markers' velocity U_0 from
    the fluid solved without it (see the module text). `length` is the box side, or (Lx, Ly)."""
    lx, ly = (length, length) if np.isscalar(length) else length
    n = len(body.points)
    terms = len(body.springs) + len(body.hinges)
    idx = np.empty((terms, 3), np.int64)
    grad = np.zeros((terms, 3, 2))
    stiff = np.empty(terms)
    _terms(body.points, body.springs, body.spring_stiffness, body.hinges, body.hinge_stiffness, idx, grad, stiff)
    m_u = np.empty((n, n))
    m_v = np.empty((n, n))
    rows = np.empty((n, 2), np.int64)
    gram(body.points, h, float(lx), float(ly), m_u, m_v, rows)
    m_u *= dt / rho
    m_v *= dt / rho
    system = np.empty((2 * n, 2 * n))
    lower, upper = _system(m_u, m_v, rows, idx, grad, stiff, dt, system)
    with _BLAS.limit(limits=1, user_api="blas"):
        drift = velocity + np.c_[m_u @ elastic[:, 0], m_v @ elastic[:, 1]]
        rhs = dt * drift.ravel()
        if 3 * (lower + upper + 1) < 2 * n:  # a narrow band: O(n b^2) instead of O(n^3)
            band = np.empty((2 * lower + upper + 1, 2 * n))  # gbsv's pivoting fills `lower` more rows
            _banded(system, lower, upper, band)
            _, _, dx, info = lapack.dgbsv(lower, upper, band, rhs, overwrite_ab=True, overwrite_b=True)
            if info != 0:
                raise np.linalg.LinAlgError(f"implicit coupling: singular system (dgbsv info {info})")
        else:
            dx = np.linalg.solve(system, rhs)
        dx = dx.reshape(n, 2)
    out = np.empty((n, 2))
    _minus_h(idx, grad, stiff, dx, out)
    return out + elastic
