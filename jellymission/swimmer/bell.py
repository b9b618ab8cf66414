"""The bell: a half-ellipse of elastic markers with a muscle region next to each tip.

Geometry (body frame, ellipse centre at the origin, symmetry axis +y): the ellipse
x^2/a^2 + y^2/b^2 = 1 with a = 0.05, b = 0.075, kept above the cut y = -0.025, so the bell is
about 0.1 wide and 0.1 tall. The bell is the authors' arc: 79 ds_ref on each side of the apex (ds_ref =
dx/2 on d0/32), so its tips stop 0.6 ds_ref short of the cut. Markers sit at arc length k ds
on both sides of the apex, ordered left tip -> apex -> right tip, with ds the largest spacing
<= dx/2 that divides that arc: 159 markers at ds = ds_ref on d0/32, 81 at ds = 79/40 ds_ref on
d0/16, 317 on d0/64. The same arc on every grid matters: cutting it at whole multiples of dx/2
instead leaves the d0/16 bell a full ds_ref shorter at each tip, and the muscles' lever arm
about the apex 1.4% short.

Elasticity: stretching springs between neighbours with stiffness kappa_s / ds, rest length
the initial spacing; torsional springs at every interior marker with stiffness EI / ds and
the initial turning angle at rest. Per-marker constants scale with 1/ds so that the
continuum bell is the same on every grid.

Muscles: a force density along the arc next to each tip, F_i s(t) tau_i, with s(t) =
max(sin(2 pi f t), 0) by default (a muscle that pulls and lets the bell recoil) or the paper's
sin(2 pi f t). The authors put a point force F_i on each of the last 19 markers (floor(79/4),
a quarter of each half) at ds_ref = 1/640. Read as the midpoint rule for a density F_i / ds_ref
on the arc [-ds_ref/2, 18.5 ds_ref] from the tip, the same density is put on any grid: each
marker carries F_i times its arc cell's overlap with that interval, over ds_ref. On d0/32
this is the authors' load exactly; on d0/16 the ten markers carry 1.5, 2, ..., 2, 1.5 F_i,
the same 19 F_i per side at the same place.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from solvers import ElasticBody, Loads
from solvers._jit import njit

from ..errors import ConfigError
from ..scales import PERIOD
from .shape import DS_REF, HALF_SEGMENTS_REF, body_frame_points, marker_spacing, place

MuscleDirection = Literal["tip_tangent", "tip_inward", "aim"]


@dataclass(frozen=True)
class BellParameters:
    stretching: float = 67.6  # kappa_s: per-spring stiffness is kappa_s / ds
    bending: float = 8.25e-4  # EI, the authors' value: per-hinge torsional stiffness is EI / ds
    frequency: float = 1.0 / PERIOD
    muscle_fraction: float = 0.25  # of each half, next to the tip
    # from each tip towards the opposite flank, aimed at the marker this fraction of the way from
    # the other tip to the apex: 0.25 points 17 degrees above the chord, as the paper's figure 1(c)
    # draws its muscle forces (see docs/swimmer.md for the other directions measured)
    muscle_direction: MuscleDirection = "aim"
    muscle_aim: float = 0.25
    # "pull": F max(sin(2 pi f t), 0), a muscle that contracts the bell and lets it recoil; "sine":
    # the paper's F sin(2 pi f t), whose negative half pushes the rim outward as hard as it pulls
    stroke: str = "pull"
    # on the paper's per-marker forces; 0.8 makes A0's mean speed over ten periods from rest at
    # d0/16 the authors' 0.45 d0/T (1.0 gives 0.57)
    force_scale: float = 0.8
    # the paper's loads act on the bell from outside: their net force (and, for A1 and A2, torque)
    # tows it. True takes that resultant back evenly over the bell, so only its deformation can
    # propel it (see docs/swimmer.md, "Towed, not self-propelled")
    self_propelled: bool = False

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


def muscle_weights(ds: float, fraction: float) -> np.ndarray:
    """Load per marker, in units of F_i, from the tip inwards: the overlap of each marker's arc cell
    [k ds - ds/2, k ds + ds/2] with the authors' muscle [-ds_ref/2, (N - 1/2) ds_ref], over ds_ref.
    The tip's cell reaches out to -ds_ref/2 whatever ds, so that the total is N on every grid."""
    count = int(np.floor(HALF_SEGMENTS_REF * fraction))
    lo, hi = -DS_REF / 2, (count - 0.5) * DS_REF
    k = np.arange(int(np.ceil(hi / ds + 0.5)) + 1)
    start = np.where(k == 0, lo, np.maximum(k * ds - ds / 2, lo))
    w = (np.minimum(k * ds + ds / 2, hi) - start) / DS_REF
    return w[w > 1e-12]


@njit(cache=True)
def _outer_face(p, offset, points, normal, lengths):
    """Bell.outer_face in one pass, numpy's arithmetic to the bit: np.gradient's central differences
    (one-sided at the tips), the tangents normalised, the arc shared half and half between markers."""
    n = p.shape[0]
    for k in range(n):
        if k == 0:
            tx, ty = (p[1, 0] - p[0, 0]) / 1.0, (p[1, 1] - p[0, 1]) / 1.0
        elif k == n - 1:
            tx, ty = (p[n - 1, 0] - p[n - 2, 0]) / 1.0, (p[n - 1, 1] - p[n - 2, 1]) / 1.0
        else:
            tx, ty = (p[k + 1, 0] - p[k - 1, 0]) / 2.0, (p[k + 1, 1] - p[k - 1, 1]) / 2.0
        norm = np.sqrt(tx * tx + ty * ty)
        tx, ty = tx / norm, ty / norm
        normal[k, 0] = -ty
        normal[k, 1] = tx
        points[k, 0] = p[k, 0] + offset * normal[k, 0]
        points[k, 1] = p[k, 1] + offset * normal[k, 1]
        lengths[k] = 0.0
    for k in range(n - 1):
        dx = p[k + 1, 0] - p[k, 0]
        dy = p[k + 1, 1] - p[k, 1]
        half = np.sqrt(dx * dx + dy * dy) / 2
        lengths[k] += half
        lengths[k + 1] += half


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
        self.muscle_weight = muscle_weights(marker_spacing(h)[0], params.muscle_fraction)
        m = len(self.muscle_weight)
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
                     half_wave=params.stroke == "pull", internal=params.self_propelled)

    def set_forces(self, left: float, right: float) -> None:
        """Muscle amplitudes (F1, F2) of the paper: per-marker forces at the reference spacing."""
        w = self.params.force_scale * self.muscle_weight
        self.body.loads.amplitude[:len(w)] = left * w
        self.body.loads.amplitude[len(w):] = right * w[::-1]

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
        points, normal, lengths = np.empty_like(p), np.empty_like(p), np.empty(len(p))
        _outer_face(p, float(offset), points, normal, lengths)
        return points, normal, lengths
