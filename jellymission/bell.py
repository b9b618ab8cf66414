"""The bell: a half-ellipse of elastic markers with a muscle region next to each tip.

Geometry (body frame, ellipse centre at the origin, symmetry axis +y): the ellipse
x^2/a^2 + y^2/b^2 = 1 with a = 0.05, b = 0.075, kept above the cut y = -0.025, so the bell is
about 0.1 wide and 0.1 tall. Markers sit at arc length k ds (k = 0, 1, ...) on both sides of
the apex with ds = dx/2 exactly, as many as fit before the cut, ordered left tip -> apex ->
right tip. At the authors' resolution (d0/32) that is 80 per side including the apex, 159
in all (the half arc is 79.6 ds, so the tips stop 0.6 ds short of the cut); d0/16 gives 79.

Elasticity: stretching springs between neighbours with stiffness kappa_s / ds, rest length
the initial spacing; torsional springs at every interior marker with stiffness EI / ds and
the initial turning angle at rest. Per-marker constants scale with 1/ds so that the
continuum bell is the same on every grid.

Muscles: the last quarter of each half (19 markers per side at d0/32) carries a point force
F_i s(t) tau_i, with s(t) = max(sin(2 pi f t), 0) by default (a muscle that pulls and lets the
bell recoil) or the paper's sin(2 pi f t). The amplitude per marker is F_i ds / ds_ref with
ds_ref = 1/640, so the action values of the paper (0.003, 0.001) are the authors' per-marker
forces at their resolution and the total muscle force does not change with the grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from solvers import ElasticBody, Loads

from .errors import ConfigError
from .scales import PERIOD

SEMI_A = 0.05
SEMI_B = 0.075
CUT = -0.025
DS_REF = 0.0015625
HALF_SEGMENTS_REF = 79

MuscleDirection = Literal["tip_tangent", "tip_inward", "aim"]


@dataclass(frozen=True)
class BellParameters:
    stretching: float = 67.6  # kappa_s: per-spring stiffness is kappa_s / ds
    bending: float = 8.25e-4  # EI, the authors' value: per-hinge torsional stiffness is EI / ds
    frequency: float = 1.0 / PERIOD
    muscle_fraction: float = 0.25  # of each half, next to the tip
    # from each tip towards the opposite flank, aimed at the marker this fraction of the way from
    # the other tip to the apex: 0.25 points 17 degrees above the chord, as the paper's figure 1(c)
    # draws its muscle forces (see README for the other directions measured)
    muscle_direction: MuscleDirection = "aim"
    muscle_aim: float = 0.25
    # "pull": F max(sin(2 pi f t), 0), a muscle that contracts the bell and lets it recoil; "sine":
    # the paper's F sin(2 pi f t), whose negative half pushes the rim outward as hard as it pulls
    stroke: str = "pull"
    # on the paper's per-marker forces; 0.8 makes A0's mean speed over ten periods from rest at
    # d0/16 the authors' 0.45 d0/T (1.0 gives 0.57)
    force_scale: float = 0.8

    def __post_init__(self) -> None:
        if self.stroke not in ("pull", "sine"):
            raise ConfigError(f"bell.stroke: must be pull or sine, got {self.stroke!r}")
        if self.muscle_direction not in ("tip_tangent", "tip_inward", "aim"):
            raise ConfigError(f"bell.muscle_direction: must be tip_tangent, tip_inward or aim, got {self.muscle_direction!r}")
        for name in ("stretching", "bending", "frequency", "force_scale"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"bell.{name}: must be positive, got {getattr(self, name)!r}")
        if not (0 < self.muscle_fraction <= 0.5 and 0 <= self.muscle_aim <= 1):
            raise ConfigError("bell.muscle_fraction must lie in (0, 0.5] and bell.muscle_aim in [0, 1]")


def _ellipse_arc() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A fine polyline of the bell from the left tip over the apex to the right tip, and its arc length."""
    theta_tip = np.arcsin(CUT / SEMI_B)  # right tip angle, below the centre
    theta = np.linspace(np.pi - theta_tip, theta_tip, 40001)
    x, y = SEMI_A * np.cos(theta), SEMI_B * np.sin(theta)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    return x, y, s


def half_arc_length() -> float:
    return float(_ellipse_arc()[2][-1] / 2)


def body_frame_points(h: float) -> np.ndarray:
    """Bell markers for grid spacing h, spaced exactly h/2 along the arc from the apex."""
    x, y, s = _ellipse_arc()
    ds = h / 2
    n_half = int(np.floor(s[-1] / 2 / ds + 1e-9))
    target = s[-1] / 2 + ds * np.arange(-n_half, n_half + 1)
    return np.c_[np.interp(target, s, x), np.interp(target, s, y)]


def place(points: np.ndarray, centre: np.ndarray, heading: float) -> np.ndarray:
    """Rotate body-frame points so the axis (+y) points along `heading` (radians, from +x), then shift
    so that the mass centre (mean of the markers) lands on `centre`."""
    rot = heading - np.pi / 2
    c, s = np.cos(rot), np.sin(rot)
    p = points - points.mean(axis=0)
    return np.c_[c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]] + np.asarray(centre, float)


class Bell:
    """The elastic bell as a solver body, plus the views of it that sensing and control need."""

    def __init__(self, h: float, centre, heading: float = np.pi / 2, params: BellParameters = BellParameters(),
                 name: str = "bell") -> None:
        self.params = params
        local = body_frame_points(h)
        n = len(local)
        self.n_half = (n - 1) // 2
        self.ds = float(np.linalg.norm(local[1] - local[0]))
        points = place(local, centre, heading)
        idx = np.arange(n)
        springs = np.c_[idx[:-1], idx[1:]]
        hinges = np.c_[idx[:-2], idx[1:-1], idx[2:]]
        rest, angle = ElasticBody.rest_state(points, springs, hinges)
        m = int(np.floor(self.n_half * params.muscle_fraction))
        self.left_muscle = idx[:m]
        self.right_muscle = idx[n - m:]
        loads = self._loads(n, m, params)
        self.body = ElasticBody(name, points, springs, params.stretching / self.ds, rest,
                                hinges, params.bending / self.ds, angle, loads)
        self.set_forces(0.0, 0.0)

    def _loads(self, n: int, m: int, params: BellParameters) -> Loads:
        left, right = self.left_muscle, self.right_muscle
        at = np.concatenate([left, right])
        if params.muscle_direction == "aim":
            # from the tip across the bell to the opposite flank: 0 aims at the other tip
            k = int(round(params.muscle_aim * self.n_half))
            to = np.concatenate([np.full(m, n - 1 - k), np.full(m, k)])
            frm = np.concatenate([np.zeros(m, np.int64), np.full(m, n - 1)])
        elif params.muscle_direction == "tip_tangent":
            # along the bell at the tip, towards the apex
            to = np.concatenate([np.full(m, 1), np.full(m, n - 2)])
            frm = np.concatenate([np.zeros(m, np.int64), np.full(m, n - 1)])
        else:
            # tip_inward: the same tangent, pointing away from the apex (towards the axis: tips curl inward)
            to = np.concatenate([np.zeros(m, np.int64), np.full(m, n - 1)])
            frm = np.concatenate([np.full(m, 1), np.full(m, n - 2)])
        return Loads(at, to, frm, np.zeros((2 * m, 2)), np.zeros(2 * m), frequency=params.frequency,
                     half_wave=params.stroke == "pull")

    def set_forces(self, left: float, right: float) -> None:
        """Muscle amplitudes (F1, F2) of the paper: per-marker forces at the reference spacing."""
        m = len(self.left_muscle)
        scale = self.params.force_scale * self.ds / DS_REF
        self.body.loads.amplitude[:m] = left * scale
        self.body.loads.amplitude[m:] = right * scale

    @property
    def points(self) -> np.ndarray:
        return self.body.points

    def centre(self) -> np.ndarray:
        return self.body.points.mean(axis=0)

    def key_points(self) -> np.ndarray:
        """Left tip, apex, right tip: the three points of the paper's state."""
        p = self.body.points
        return p[[0, self.n_half, -1]].copy()

    def heading(self) -> float:
        """Direction of the symmetry axis, centre -> apex, radians from +x."""
        d = self.body.points[self.n_half] - self.centre()
        return float(np.arctan2(d[1], d[0]))

    def outer_face(self, offset: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sample points `offset` outside the exumbrellar (convex) face, their outward normals and
        the arc length each stands for. Markers run left -> apex -> right, clockwise over the top,
        so the outside lies to the left of the tangent."""
        p = self.body.points
        t = np.gradient(p, axis=0)
        t /= np.linalg.norm(t, axis=1, keepdims=True)
        normal = np.c_[-t[:, 1], t[:, 0]]
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        lengths = np.zeros(len(p))
        lengths[:-1] += seg / 2
        lengths[1:] += seg / 2
        return p + offset * normal, normal, lengths
