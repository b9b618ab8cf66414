"""What we measure on a flow: energy, momentum, divergence, vorticity, and the force and
torque on a structure, either from its Lagrangian forces or from the traction on one face.

Sign convention: every force and torque returned here acts ON the structure, counter-
clockwise torque positive.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .delta import wrap


def kinetic_energy(u: np.ndarray, v: np.ndarray, h: float, rho: float = 1.0) -> float:
    return 0.5 * rho * float(np.sum(u * u) + np.sum(v * v)) * h * h


def momentum(u: np.ndarray, v: np.ndarray, h: float, rho: float = 1.0) -> np.ndarray:
    return rho * h * h * np.array([u.sum(), v.sum()])


def divergence(u: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:
    """Cell-centred discrete divergence, the quantity the projection zeroes."""
    return (np.roll(u, -1, axis=0) - u + np.roll(v, -1, axis=1) - v) / h


def vorticity(u: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:
    """dv/dx - du/dy at the cell corners (i h, j h)."""
    return (v - np.roll(v, 1, axis=0) - u + np.roll(u, 1, axis=1)) / h


def polygon_area(points: np.ndarray) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@njit(cache=True, inline="always")
def _block_sum(a, first, n):
    """numpy's pairwise sum for n <= 128: eight running sums, then the rest one by one."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[first + i]
        return res
    r0, r1, r2, r3 = a[first], a[first + 1], a[first + 2], a[first + 3]
    r4, r5, r6, r7 = a[first + 4], a[first + 5], a[first + 6], a[first + 7]
    i = 8
    whole = n - n % 8
    while i < whole:
        r0 += a[first + i]
        r1 += a[first + i + 1]
        r2 += a[first + i + 2]
        r3 += a[first + i + 3]
        r4 += a[first + i + 4]
        r5 += a[first + i + 5]
        r6 += a[first + i + 6]
        r7 += a[first + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[first + i]
        i += 1
    return res


@njit(cache=True)
def pairwise_sum(a, first, n):
    """numpy's sum of a[first:first + n] to the bit: blocks of eight running sums up to 128 values,
    halves (cut at a multiple of 8) above, written as a loop over the halving tree's leaves (a
    cached recursive kernel called from another crashed Numba). The sensors sum here what they
    summed with np.sum."""
    if n <= 128:
        return _block_sum(a, first, n)
    # depth-first over the halving tree: each level keeps the sum of its finished left half
    starts = np.empty(64, np.int64)
    sizes = np.empty(64, np.int64)
    left = np.empty(64)
    stage = np.zeros(64, np.int64)  # 0: left half next, 1: right half next
    depth = 0
    starts[0], sizes[0] = first, n
    result = 0.0
    while depth >= 0:
        m = sizes[depth]
        half = m // 2
        half -= half % 8
        if stage[depth] == 0:
            child_first, child_n = starts[depth], half
        else:
            child_first, child_n = starts[depth] + half, m - half
        if child_n <= 128:
            value = _block_sum(a, child_first, child_n)
        else:  # descend
            depth += 1
            starts[depth], sizes[depth], stage[depth] = child_first, child_n, 0
            continue
        # a finished child: climb while the finished one is a right half
        while True:
            if stage[depth] == 0:
                left[depth] = value
                stage[depth] = 1
                break
            value = left[depth] + value
            depth -= 1
            if depth < 0:
                result = value
                break
    return result


@njit(cache=True)
def _lagrangian(points, forces, centre, moment):
    fx = 0.0
    fy = 0.0
    for k in range(points.shape[0]):  # numpy sums down a column in order
        fx += forces[k, 0]
        fy += forces[k, 1]
        moment[k] = (points[k, 0] - centre[0]) * forces[k, 1] - (points[k, 1] - centre[1]) * forces[k, 0]
    return -fx, -fy, -(0.0 + pairwise_sum(moment, 0, points.shape[0]))


def lagrangian_force_torque(points: np.ndarray, forces: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, float]:
    """The structure pushes +F_k into the fluid, so the fluid pushes -sum F_k back on it."""
    fx, fy, torque = _lagrangian(points, forces, np.asarray(centre, dtype=np.float64), np.empty(len(points)))
    return np.array([fx, fy]), torque


@njit(cache=True, inline="always")
def _bilinear(kind, u, v, p, h, sx, sy):
    """Bilinear interpolation, at grid coordinates (sx, sy) of its own lattice, of one quantity:
    0 p, 1 du/dx, 2 dvdy (cell centres), 3 du/dy, 4 dv/dx (corners), each MAC difference formed
    at the four lattice points only, so sampling a face costs nothing per grid cell."""
    nx, ny = p.shape
    i0 = int(np.floor(sx))
    j0 = int(np.floor(sy))
    tx = sx - i0
    ty = sy - j0
    acc = 0.0
    for a in range(2):
        i = wrap(i0 + a, nx)
        wa = tx if a else 1.0 - tx
        for b in range(2):
            j = wrap(j0 + b, ny)
            wb = ty if b else 1.0 - ty
            if kind == 0:
                f = p[i, j]
            elif kind == 1:
                f = (u[wrap(i + 1, nx), j] - u[i, j]) / h
            elif kind == 2:
                f = (v[i, wrap(j + 1, ny)] - v[i, j]) / h
            elif kind == 3:
                f = (u[i, j] - u[i, wrap(j - 1, ny)]) / h
            else:
                f = (v[i, j] - v[wrap(i - 1, nx), j]) / h
            acc += wa * wb * f
    return acc


@njit(cache=True)
def _stress_samples(u, v, p, h, points, out):
    """out[k] = (p, du/dx, du/dy, dv/dx, dv/dy) at each point, each from its natural MAC location."""
    for k in range(points.shape[0]):
        cx = points[k, 0] / h
        cy = points[k, 1] / h
        out[k, 0] = _bilinear(0, u, v, p, h, cx - 0.5, cy - 0.5)
        out[k, 1] = _bilinear(1, u, v, p, h, cx - 0.5, cy - 0.5)
        out[k, 2] = _bilinear(3, u, v, p, h, cx, cy)
        out[k, 3] = _bilinear(4, u, v, p, h, cx, cy)
        out[k, 4] = _bilinear(2, u, v, p, h, cx - 0.5, cy - 0.5)


@njit(cache=True)
def _traction(samples, mu, points, normals, lengths, centre, work):
    n = points.shape[0]
    tx = work[0]
    ty = work[1]
    for k in range(n):
        pr, ux, uy, vx, vy = samples[k, 0], samples[k, 1], samples[k, 2], samples[k, 3], samples[k, 4]
        nx, ny = normals[k, 0], normals[k, 1]
        tx[k] = -pr * nx + mu * (2 * ux * nx + (uy + vx) * ny)
        ty[k] = -pr * ny + mu * ((uy + vx) * nx + 2 * vy * ny)
    for k in range(n):
        work[2, k] = tx[k] * lengths[k]
        work[3, k] = ty[k] * lengths[k]
        work[4, k] = ((points[k, 0] - centre[0]) * ty[k] - (points[k, 1] - centre[1]) * tx[k]) * lengths[k]
    return (0.0 + pairwise_sum(work[2], 0, n), 0.0 + pairwise_sum(work[3], 0, n),
            0.0 + pairwise_sum(work[4], 0, n))


def traction_force_torque(u, v, p, h, mu, points, normals, lengths, centre) -> tuple[np.ndarray, float]:
    """Integrate t = (-p I + mu (grad u + grad u^T)) n over sample points on a face.

    `normals` point from the structure into the fluid and `lengths` are the arc lengths each
    sample stands for. Samples should sit outside the delta kernel's support (>= 2h off the
    membrane), where the fluid stress is smooth.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    s = np.empty((len(pts), 5))
    _stress_samples(u, v, p, h, pts, s)
    fx, fy, torque = _traction(s, float(mu), pts, np.ascontiguousarray(normals, dtype=np.float64),
                               np.ascontiguousarray(lengths, dtype=np.float64),
                               np.asarray(centre, dtype=np.float64), np.empty((5, len(pts))))
    return np.array([fx, fy]), torque
