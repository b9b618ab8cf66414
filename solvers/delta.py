"""Peskin's 4-point regularised delta, and the spreading and interpolation it defines.

delta_h(x, y) = phi(x/h) phi(y/h) / h^2 with phi the standard 4-point kernel (Peskin 2002):
it sums to one on the grid and sum phi^2 = 3/8 for every shift, so spreading conserves
force and momentum exactly and interpolation is translation invariant to ~1%. Staggering
enters through the offsets: u lives at (i, j + 1/2), v at (i + 1/2, j), p at (i + 1/2, j + 1/2).
Markers may sit anywhere; indices wrap periodically, on each axis by its own count.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(cache=True, inline="always")
def _phi(r):
    r = abs(r)
    if r < 1.0:
        return (3.0 - 2.0 * r + np.sqrt(1.0 + 4.0 * r - 4.0 * r * r)) * 0.125
    if r < 2.0:
        return (5.0 - 2.0 * r - np.sqrt(-7.0 + 12.0 * r - 4.0 * r * r)) * 0.125
    return 0.0


@njit(cache=True, inline="always")
def _weights(s, w):
    """Stencil base index for grid coordinate s (in cells) and the four weights into w."""
    base = int(np.floor(s)) - 1
    for m in range(4):
        w[m] = _phi(s - (base + m))
    return base


@njit(cache=True, inline="always")
def wrap(i, n):
    """i mod n. A stencil index is at most a few cells outside [0, n), so one compare and add
    does it; the division of % (needed once counts are not powers of two, where & did it)
    is kept for points further out, which a checked marker never is."""
    if i < 0:
        i += n
    elif i >= n:
        i -= n
    if i < 0 or i >= n:
        i %= n
    return i


@njit(cache=True, inline="always")
def _interp_component(f, sx, sy, wx, wy):
    """sum of f over the 4x4 stencil at grid coordinates (sx, sy) of f's own lattice."""
    return _interp_known(f, _weights(sx, wx), _weights(sy, wy), wx, wy)


@njit(cache=True, inline="always")
def _spread_component(f, sx, sy, value, wx, wy):
    _spread_known(f, _weights(sx, wx), _weights(sy, wy), value, wx, wy)


@njit(cache=True)
def interpolate(u, v, points, h, out):
    """out[k] = sum_x (u, v)(x) delta_h(x - X_k) h^2 on the staggered grid."""
    wx = np.empty(4)
    wy = np.empty(4)
    inv_h = 1.0 / h
    for k in range(points.shape[0]):
        sx = points[k, 0] * inv_h
        sy = points[k, 1] * inv_h
        out[k, 0] = _interp_component(u, sx, sy - 0.5, wx, wy)  # u at (i h, (j + 1/2) h)
        out[k, 1] = _interp_component(v, sx - 0.5, sy, wx, wy)  # v at ((i + 1/2) h, j h)


@njit(cache=True)
def spread(fu, fv, points, forces, h, scale):
    """fu, fv += scale * sum_k F_k delta_h(x - X_k): point forces to force densities."""
    wx = np.empty(4)
    wy = np.empty(4)
    inv_h = 1.0 / h
    c = scale * inv_h * inv_h
    for k in range(points.shape[0]):
        sx = points[k, 0] * inv_h
        sy = points[k, 1] * inv_h
        _spread_component(fu, sx, sy - 0.5, c * forces[k, 0], wx, wy)
        _spread_component(fv, sx - 0.5, sy, c * forces[k, 1], wx, wy)


@njit(cache=True)
def stencils(points, h, bases, weights):
    """Each marker's stencils, for markers that never move (rigid boundaries): bases (n, 4) and
    weights (n, 4, 4) of u's lattice (x, y - 1/2) and of v's (x - 1/2, y), as interpolate and spread
    compute them. Their four weights cost four square roots each, most of a rigid marker's step."""
    inv_h = 1.0 / h
    for k in range(points.shape[0]):
        sx = points[k, 0] * inv_h
        sy = points[k, 1] * inv_h
        bases[k, 0] = _weights(sx, weights[k, 0])
        bases[k, 1] = _weights(sy - 0.5, weights[k, 1])
        bases[k, 2] = _weights(sx - 0.5, weights[k, 2])
        bases[k, 3] = _weights(sy, weights[k, 3])


@njit(cache=True, inline="always")
def _interp_known(f, bx, by, wx, wy):
    nx, ny = f.shape
    acc = 0.0
    for a in range(4):
        i = wrap(bx + a, nx)
        row = 0.0
        for b in range(4):
            row += wy[b] * f[i, wrap(by + b, ny)]
        acc += wx[a] * row
    return acc


@njit(cache=True, inline="always")
def _spread_known(f, bx, by, value, wx, wy):
    nx, ny = f.shape
    for a in range(4):
        i = wrap(bx + a, nx)
        wa = wx[a] * value
        for b in range(4):
            f[i, wrap(by + b, ny)] += wa * wy[b]


@njit(cache=True)
def interpolate_known(u, v, bases, weights, out):
    """interpolate, from the stencils that `stencils` made: the same sums to the bit."""
    for k in range(bases.shape[0]):
        out[k, 0] = _interp_known(u, bases[k, 0], bases[k, 1], weights[k, 0], weights[k, 1])
        out[k, 1] = _interp_known(v, bases[k, 2], bases[k, 3], weights[k, 2], weights[k, 3])


@njit(cache=True)
def spread_known(fu, fv, bases, weights, forces, h, scale):
    """spread, from the stencils that `stencils` made: the same sums to the bit."""
    inv_h = 1.0 / h
    c = scale * inv_h * inv_h
    for k in range(bases.shape[0]):
        _spread_known(fu, bases[k, 0], bases[k, 1], c * forces[k, 0], weights[k, 0], weights[k, 1])
        _spread_known(fv, bases[k, 2], bases[k, 3], c * forces[k, 1], weights[k, 2], weights[k, 3])
