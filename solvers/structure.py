"""Elastic Lagrangian structures: markers tied by stretching springs and torsional (bending) springs,
driven by applied loads. All Lagrangian forces here are point forces (IBAMR's convention), so
their sum is what the structure pushes into the fluid.

Bending is a torsional spring on the turning angle at each hinge, E = K/2 (theta - theta0)^2.
Unlike a second-difference beam with a fixed rest vector, it is invariant under rotation, so
a swimmer that turns feels no spurious restoring torque.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._jit import njit
from .delta import interpolate
from .errors import SolverInputError


@njit(cache=True)
def elastic_forces(x, springs, k_spring, rest, hinges, k_hinge, theta0,
                   load_at, load_to, load_from, load_dir, load_amp, load_factor, load_internal, out):
    """Sum the spring, hinge and load forces on every marker into `out` (overwritten)."""
    out[:] = 0.0
    for s in range(springs.shape[0]):
        a, b = springs[s, 0], springs[s, 1]
        dx = x[b, 0] - x[a, 0]
        dy = x[b, 1] - x[a, 1]
        length = np.sqrt(dx * dx + dy * dy)
        t = k_spring[s] * (length - rest[s]) / length
        out[a, 0] += t * dx
        out[a, 1] += t * dy
        out[b, 0] -= t * dx
        out[b, 1] -= t * dy
    for q in range(hinges.shape[0]):
        a, b, c = hinges[q, 0], hinges[q, 1], hinges[q, 2]
        e1x = x[b, 0] - x[a, 0]
        e1y = x[b, 1] - x[a, 1]
        e2x = x[c, 0] - x[b, 0]
        e2y = x[c, 1] - x[b, 1]
        theta = np.arctan2(e1x * e2y - e1y * e2x, e1x * e2x + e1y * e2y)
        m = -k_hinge[q] * (theta - theta0[q])
        l1 = e1x * e1x + e1y * e1y
        l2 = e2x * e2x + e2y * e2y
        # gradient of theta w.r.t. X_a is perp(e1)/|e1|^2, w.r.t. X_c is perp(e2)/|e2|^2
        gax = -e1y / l1
        gay = e1x / l1
        gcx = -e2y / l2
        gcy = e2x / l2
        out[a, 0] += m * gax
        out[a, 1] += m * gay
        out[c, 0] += m * gcx
        out[c, 1] += m * gcy
        out[b, 0] -= m * (gax + gcx)
        out[b, 1] -= m * (gay + gcy)
    n = x.shape[0]
    cx = 0.0
    cy = 0.0
    for k in range(n):
        cx += x[k, 0] / n
        cy += x[k, 1] / n
    fx = 0.0
    fy = 0.0
    torque = 0.0
    for p in range(load_at.shape[0]):
        k = load_at[p]
        if load_to[p] >= 0:
            dx = x[load_to[p], 0] - x[load_from[p], 0]
            dy = x[load_to[p], 1] - x[load_from[p], 1]
            inv = 1.0 / np.sqrt(dx * dx + dy * dy)
            dx *= inv
            dy *= inv
        else:
            dx = load_dir[p, 0]
            dy = load_dir[p, 1]
        f = load_amp[p] * load_factor
        out[k, 0] += f * dx
        out[k, 1] += f * dy
        fx += f * dx
        fy += f * dy
        torque += (x[k, 0] - cx) * f * dy - (x[k, 1] - cy) * f * dx
    if load_internal and n > 1:
        # take the loads' resultant back as a uniform force and a rigid rotation field
        inertia = 0.0
        for k in range(n):
            inertia += (x[k, 0] - cx) ** 2 + (x[k, 1] - cy) ** 2
        w = torque / inertia
        for k in range(n):
            out[k, 0] -= fx / n - w * (x[k, 1] - cy)
            out[k, 1] -= fy / n + w * (x[k, 0] - cx)


@njit(cache=True)
def advance(u, v, points, h, dt, lx, ly, velocity, moved):
    """velocity <- J(X) u at the markers, moved <- X + dt velocity; returns the markers' largest
    velocity component (NaN if any is NaN) and whether every moved marker lies in [0, lx) x [0, ly),
    for the step's checks before the markers take their new place."""
    interpolate(u, v, points, h, velocity)
    speed = 0.0
    inside = True
    for k in range(points.shape[0]):
        for c in range(2):
            s = abs(velocity[k, c])
            if s > speed or s != s:
                speed = s
            x = points[k, c] + dt * velocity[k, c]
            moved[k, c] = x
            if x < 0.0:
                inside = False
        if moved[k, 0] >= lx or moved[k, 1] >= ly:
            inside = False
    return speed, inside


def _ints(a, cols: int) -> np.ndarray:
    return np.asarray(a, dtype=np.int64).reshape(-1, cols) if np.size(a) else np.zeros((0, cols), np.int64)


@dataclass
class Loads:
    """Point forces amplitude_p * sin(2 pi f t + phase) along a direction, on chosen markers.

    The direction of load p is the unit vector X[to_p] - X[from_p] evaluated every step (a
    tangential load that follows the deforming body), or the fixed `direction[p]` where to_p < 0.
    `amplitude` may be changed between steps: that is how a controller acts.
    """

    at: np.ndarray
    to: np.ndarray
    frm: np.ndarray
    direction: np.ndarray
    amplitude: np.ndarray
    frequency: float = 0.0
    phase: float = 0.0
    half_wave: bool = False  # keep only the positive half of the sine: a muscle pulls, never pushes
    # internal: the loads' net force and torque (about the markers' centroid) are taken back evenly
    # from every marker, so the loads deform the body but cannot tow or spin it
    internal: bool = False

    def __post_init__(self) -> None:
        self.half_wave = bool(self.half_wave)
        self.internal = bool(self.internal)
        self.at = np.asarray(self.at, dtype=np.int64).ravel()
        m = len(self.at)
        self.to = np.broadcast_to(np.asarray(self.to, dtype=np.int64), (m,)).copy()
        self.frm = np.broadcast_to(np.asarray(self.frm, dtype=np.int64), (m,)).copy()
        self.direction = np.broadcast_to(np.asarray(self.direction, dtype=np.float64), (m, 2)).copy()
        self.amplitude = np.broadcast_to(np.asarray(self.amplitude, dtype=np.float64), (m,)).copy()

    @classmethod
    def none(cls) -> "Loads":
        return cls(np.zeros(0, np.int64), -1, -1, np.zeros(2), 0.0)

    def factor(self, t: float) -> float:
        if self.frequency == 0.0:
            return float(np.cos(self.phase))
        s = float(np.sin(2.0 * np.pi * self.frequency * t + self.phase))
        return max(s, 0.0) if self.half_wave else s


@dataclass
class ElasticBody:
    """A named set of markers with springs (pairs), hinges (triplets) and loads."""

    name: str
    points: np.ndarray
    springs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    spring_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(0))
    spring_rest: np.ndarray = field(default_factory=lambda: np.zeros(0))
    hinges: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))
    hinge_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(0))
    hinge_rest: np.ndarray = field(default_factory=lambda: np.zeros(0))
    loads: Loads = field(default_factory=Loads.none)

    def __post_init__(self) -> None:
        self.points = np.ascontiguousarray(self.points, dtype=np.float64)
        n = len(self.points)
        self.springs = _ints(self.springs, 2)
        self.hinges = _ints(self.hinges, 3)
        m, q = len(self.springs), len(self.hinges)
        self.spring_stiffness = np.broadcast_to(np.asarray(self.spring_stiffness, float), (m,)).copy()
        self.spring_rest = np.broadcast_to(np.asarray(self.spring_rest, float), (m,)).copy()
        self.hinge_stiffness = np.broadcast_to(np.asarray(self.hinge_stiffness, float), (q,)).copy()
        self.hinge_rest = np.broadcast_to(np.asarray(self.hinge_rest, float), (q,)).copy()
        for what, idx in (("springs", self.springs), ("hinges", self.hinges), ("loads.at", self.loads.at)):
            if idx.size and (idx.min() < 0 or idx.max() >= n):
                raise SolverInputError(f"body '{self.name}'.{what}: marker index out of range 0..{n - 1}")
        if np.any(self.spring_stiffness < 0) or np.any(self.hinge_stiffness < 0):
            raise SolverInputError(f"body '{self.name}': stiffness must be non-negative")
        if m and np.any(self.spring_rest <= 0):
            raise SolverInputError(f"body '{self.name}'.spring_rest: rest lengths must be positive")
        self.forces = np.zeros_like(self.points)

    @staticmethod
    def rest_state(points: np.ndarray, springs: np.ndarray, hinges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rest lengths and rest angles that make `points` the unloaded shape."""
        p = np.asarray(points, float)
        s = _ints(springs, 2)
        h = _ints(hinges, 3)
        rest = np.linalg.norm(p[s[:, 1]] - p[s[:, 0]], axis=1)
        e1 = p[h[:, 1]] - p[h[:, 0]]
        e2 = p[h[:, 2]] - p[h[:, 1]]
        theta = np.arctan2(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0], np.einsum("ij,ij->i", e1, e2))
        return rest, theta

    def load_forces(self, t: float) -> np.ndarray:
        """The loads alone (springs and hinges left out), in a new array."""
        ld = self.loads
        out = np.empty_like(self.points)
        none = np.zeros((0, 2), np.int64)
        elastic_forces(self.points, none, self.spring_stiffness[:0], self.spring_rest[:0], np.zeros((0, 3), np.int64),
                       self.hinge_stiffness[:0], self.hinge_rest[:0],
                       ld.at, ld.to, ld.frm, ld.direction, ld.amplitude, ld.factor(t), ld.internal, out)
        return out

    def compute_forces(self, t: float) -> np.ndarray:
        ld = self.loads
        elastic_forces(self.points, self.springs, self.spring_stiffness, self.spring_rest,
                       self.hinges, self.hinge_stiffness, self.hinge_rest,
                       ld.at, ld.to, ld.frm, ld.direction, ld.amplitude, ld.factor(t), ld.internal, self.forces)
        return self.forces
