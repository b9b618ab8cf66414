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


@njit(cache=True, inline="always")
def _overlap_known(base, w_a, s_b, s_own, base_b, w_b):
    """_overlap, reading phi(s_b - g) from marker b's own stencil weights where s_b is b's own
    coordinate to the bit: the same products in the same order, without the 4 square roots a
    weight costs. Two coordinates within a factor 2 of each other subtract exactly (Sterbenz),
    so a + (b - a) is b again for neighbours away from the box's corner; a pair where it is not
    (near the origin, or a periodic image) takes the weights afresh."""
    if s_b != s_own:
        return _overlap(base, w_a, s_b)
    acc = 0.0
    for m in range(4):
        k = base + m - base_b
        acc += w_a[m] * (w_b[k] if 0 <= k < 4 else 0.0)  # phi is zero beyond b's 4 nodes
    return acc


@njit(cache=True)
def gram(points, h, lx, ly, scale, out_u, out_v, rows, coords, bases, weights):
    """scale (J S)_ij per velocity component on the MAC grid, in 1/h^2 units of force -> velocity;
    rows[j] is the range [first, last + 1) of the rows i where column j can be nonzero. The box is
    lx x ly: each axis has its own period. coords (n, 4), bases (n, 4) and weights (n, 4, 4) are
    work arrays: each marker's x, x - 1/2, y, y - 1/2 in cells and their stencils."""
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
        xj = points[j, 0] * inv_h
        yj = points[j, 1] * inv_h
        coords[j, 0] = xj
        coords[j, 1] = xj - 0.5
        coords[j, 2] = yj
        coords[j, 3] = yj - 0.5
        for c in range(4):  # x and y on their own lattice, and half a cell off
            bases[j, c] = _weights(coords[j, c], weights[j, c])
    for i in range(n):
        xi = coords[i, 0]
        yi = coords[i, 2]
        bx, bxh, by, byh = bases[i, 0], bases[i, 1], bases[i, 2], bases[i, 3]
        wx, wxh, wy, wyh = weights[i, 0], weights[i, 1], weights[i, 2], weights[i, 3]
        for j in range(n):
            dx = coords[j, 0] - xi
            dy = coords[j, 2] - yi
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
            ou = (_overlap_known(bx, wx, xi + dx, coords[j, 0], bases[j, 0], weights[j, 0])
                  * _overlap_known(byh, wyh, yi - 0.5 + dy, coords[j, 3], bases[j, 3], weights[j, 3]))
            ov = (_overlap_known(bxh, wxh, xi - 0.5 + dx, coords[j, 1], bases[j, 1], weights[j, 1])
                  * _overlap_known(by, wy, yi + dy, coords[j, 2], bases[j, 2], weights[j, 2]))
            out_u[i, j] = ou * inv_h * inv_h * scale
            out_v[i, j] = ov * inv_h * inv_h * scale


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


@njit(cache=True)
def _drift_rhs(velocity, mf_u, mf_v, dt, out):
    """out = dt (U_0 + M F(X^n)), flattened (marker, component)."""
    for k in range(velocity.shape[0]):
        out[2 * k] = dt * (velocity[k, 0] + mf_u[k])
        out[2 * k + 1] = dt * (velocity[k, 1] + mf_v[k])


@njit(cache=True)
def _add_elastic(change, elastic, out):
    """out = F(X^n) - H dX, the elastic force at the end of the step."""
    for k in range(out.shape[0]):
        out[k, 0] = change[k, 0] + elastic[k, 0]
        out[k, 1] = change[k, 1] + elastic[k, 1]


class _OneBlasThread:
    """BLAS held at one thread for the block, restored after. threadpoolctl's own `limit` asks every
    loaded library for its state on each entry, 20 us a step; its controllers are looked up once here."""

    def __init__(self) -> None:
        self._libs = _BLAS.select(user_api="blas").lib_controllers
        self._saved: list[int] = []

    def __enter__(self) -> None:
        self._saved = [lib.num_threads for lib in self._libs]
        for lib, n in zip(self._libs, self._saved):
            if n != 1:
                lib.set_num_threads(1)

    def __exit__(self, *exc) -> None:
        for lib, n in zip(self._libs, self._saved):
            if n != 1:
                lib.set_num_threads(n)


_ONE_BLAS_THREAD = _OneBlasThread()


class ImplicitElastic:
    """The implicit elastic force of one body, with its work arrays made once (a step allocates nothing).

    force(elastic, velocity, out) writes F(X^n) - H dX into out, given the body's elastic force
    F(X^n) and its markers' velocity U_0 from the fluid solved without it (see the module text)."""

    def __init__(self, body, h: float, length, dt: float, rho: float) -> None:
        self.body = body
        self.h, self.dt, self.scale = float(h), float(dt), dt / rho
        self.lx, self.ly = (float(length), float(length)) if np.isscalar(length) else map(float, length)
        n = len(body.points)
        terms = len(body.springs) + len(body.hinges)
        self.idx = np.empty((terms, 3), np.int64)
        self.grad = np.zeros((terms, 3, 2))
        self.stiff = np.empty(terms)
        self.m_u = np.empty((n, n))
        self.m_v = np.empty((n, n))
        self.rows = np.empty((n, 2), np.int64)
        self.coords = np.empty((n, 4))
        self.bases = np.empty((n, 4), np.int64)
        self.weights = np.empty((n, 4, 4))
        self.system = np.empty((2 * n, 2 * n))
        self.rhs = np.empty(2 * n)
        self.change = np.empty((n, 2))
        self._bands: dict[tuple[int, int], np.ndarray] = {}

    def force(self, elastic: np.ndarray, velocity: np.ndarray, out: np.ndarray) -> np.ndarray:
        b = self.body
        n = len(b.points)
        _terms(b.points, b.springs, b.spring_stiffness, b.hinges, b.hinge_stiffness, self.idx, self.grad, self.stiff)
        m_u, m_v = self.m_u, self.m_v
        gram(b.points, self.h, self.lx, self.ly, self.scale, m_u, m_v, self.rows, self.coords, self.bases, self.weights)
        lower, upper = _system(m_u, m_v, self.rows, self.idx, self.grad, self.stiff, self.dt, self.system)
        with _ONE_BLAS_THREAD:
            _drift_rhs(velocity, m_u @ elastic[:, 0], m_v @ elastic[:, 1], self.dt, self.rhs)
            if 3 * (lower + upper + 1) < 2 * n:  # a narrow band: O(n b^2) instead of O(n^3)
                band = self._bands.get((lower, upper))
                if band is None:  # gbsv's pivoting fills `lower` more rows
                    band = self._bands[lower, upper] = np.empty((2 * lower + upper + 1, 2 * n))
                _banded(self.system, lower, upper, band)
                _, _, dx, info = lapack.dgbsv(lower, upper, band, self.rhs, overwrite_ab=True, overwrite_b=True)
                if info != 0:
                    raise np.linalg.LinAlgError(f"implicit coupling: singular system (dgbsv info {info})")
            else:
                dx = np.linalg.solve(self.system, self.rhs)
        _minus_h(self.idx, self.grad, self.stiff, dx.reshape(n, 2), self.change)
        _add_elastic(self.change, elastic, out)
        return out


def implicit_elastic_force(body, elastic: np.ndarray, velocity: np.ndarray, h: float, length, dt: float,
                           rho: float) -> np.ndarray:
    """F(X^n) - H dX for one body, in a new array (ImplicitElastic keeps its work arrays between steps).
    `length` is the box side, or (Lx, Ly)."""
    return ImplicitElastic(body, h, length, dt, rho).force(elastic, velocity, np.empty_like(elastic))
