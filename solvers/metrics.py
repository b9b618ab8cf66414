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


def lagrangian_force_torque(points: np.ndarray, forces: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, float]:
    """The structure pushes +F_k into the fluid, so the fluid pushes -sum F_k back on it."""
    r = points - centre
    force = -forces.sum(axis=0)
    torque = -float(np.sum(r[:, 0] * forces[:, 1] - r[:, 1] * forces[:, 0]))
    return force, torque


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


def traction_force_torque(u, v, p, h, mu, points, normals, lengths, centre) -> tuple[np.ndarray, float]:
    """Integrate t = (-p I + mu (grad u + grad u^T)) n over sample points on a face.

    `normals` point from the structure into the fluid and `lengths` are the arc lengths each
    sample stands for. Samples should sit outside the delta kernel's support (>= 2h off the
    membrane), where the fluid stress is smooth.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    s = np.empty((len(pts), 5))
    _stress_samples(u, v, p, h, pts, s)
    pr, ux, uy, vx, vy = s.T
    nx, ny = normals[:, 0], normals[:, 1]
    tx = -pr * nx + mu * (2 * ux * nx + (uy + vx) * ny)
    ty = -pr * ny + mu * ((uy + vx) * nx + 2 * vy * ny)
    force = np.array([np.sum(tx * lengths), np.sum(ty * lengths)])
    r = pts - centre
    torque = float(np.sum((r[:, 0] * ty - r[:, 1] * tx) * lengths))
    return force, torque
