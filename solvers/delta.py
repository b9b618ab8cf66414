"""Peskin's 4-point regularised delta, and the spreading and interpolation it defines.

delta_h(x, y) = phi(x/h) phi(y/h) / h^2 with phi the standard 4-point kernel (Peskin 2002):
it sums to one on the grid and sum phi^2 = 3/8 for every shift, so spreading conserves
force and momentum exactly and interpolation is translation invariant to ~1%. Staggering
enters through the offsets: u lives at (i, j + 1/2), v at (i + 1/2, j), p at (i + 1/2, j + 1/2).
Markers may sit anywhere; indices wrap periodically.
"""

from __future__ import annotations

import numpy as np
from numba import njit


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


@njit(cache=True)
def interpolate(u, v, points, h, out):
    """out[k] = sum_x (u, v)(x) delta_h(x - X_k) h^2 on the staggered grid."""
    n = u.shape[0]
    mask = n - 1
    wx = np.empty(4)
    wy = np.empty(4)
    inv_h = 1.0 / h
    for k in range(points.shape[0]):
        sx = points[k, 0] * inv_h
        sy = points[k, 1] * inv_h
        # u at (i h, (j + 1/2) h)
        bx = _weights(sx, wx)
        by = _weights(sy - 0.5, wy)
        acc = 0.0
        for a in range(4):
            i = (bx + a) & mask
            row = 0.0
            for b in range(4):
                row += wy[b] * u[i, (by + b) & mask]
            acc += wx[a] * row
        out[k, 0] = acc
        # v at ((i + 1/2) h, j h)
        bx = _weights(sx - 0.5, wx)
        by = _weights(sy, wy)
        acc = 0.0
        for a in range(4):
            i = (bx + a) & mask
            row = 0.0
            for b in range(4):
                row += wy[b] * v[i, (by + b) & mask]
            acc += wx[a] * row
        out[k, 1] = acc


@njit(cache=True)
def spread(fu, fv, points, forces, h, scale):
    """fu, fv += scale * sum_k F_k delta_h(x - X_k): point forces to force densities."""
    n = fu.shape[0]
    mask = n - 1
    wx = np.empty(4)
    wy = np.empty(4)
    inv_h = 1.0 / h
    c = scale * inv_h * inv_h
    for k in range(points.shape[0]):
        sx = points[k, 0] * inv_h
        sy = points[k, 1] * inv_h
        fx = c * forces[k, 0]
        fy = c * forces[k, 1]
        bx = _weights(sx, wx)
        by = _weights(sy - 0.5, wy)
        for a in range(4):
            i = (bx + a) & mask
            wa = wx[a] * fx
            for b in range(4):
                fu[i, (by + b) & mask] += wa * wy[b]
        bx = _weights(sx - 0.5, wx)
        by = _weights(sy, wy)
        for a in range(4):
            i = (bx + a) & mask
            wa = wx[a] * fy
            for b in range(4):
                fv[i, (by + b) & mask] += wa * wy[b]
