"""Contact between elastic bodies and rigid boundaries: a short-range repulsion on the body's markers.

Why. Each immersed marker acts on the fluid through a delta kernel two cells wide on either side. A
rigid boundary's feedback forcing holds its kernels' fluid still; an elastic body's markers move with
the fluid interpolated through their own kernels. Once a body's markers come within a couple of cells
of a wall's, the kernels overlap: the wall holds still the very fluid the body moves with, and a
massless body can then neither swim off nor turn. In the fluid missions a bell that touched a wall
was held there for 100 periods, choosing the clockwise turn its route asked for 50 times and turning
7 degrees (docs/results.md). That is the discretisation, not the fluid: a gap thinner than a cell is
not resolved at all, and lubrication in a real gap resists approach, not sliding or turning.

What. The markers of an elastic body closer than `cells` grid cells to the nearest rigid marker are
pushed along the line from that marker with

    F = strength * max|F_body| * (1 - d / d_c)^2,     d_c = cells * h,

added to the body's own forces before they are spread (the short-range repulsion of particulate
flows, Glowinski et al. 2001, here scaled by the body's largest marker force at that step, so that at
full overlap the wall pushes as hard as the body's strongest spring or muscle load pulls, on any grid
and in any phase of the stroke). The reaction on the rigid boundary is not spread: its feedback
forcing holds its fluid still whatever is added there. Beyond d_c nothing changes, bit for bit.

Between two elastic bodies (a team of bells in one fluid) the same overlap holds both: each moves
with fluid the other's kernels drag along, and two bells that touched would swim as one. The same
repulsion acts between them (`push_apart`), each marker pushed from the other body's nearest marker
with the strength of its own body's largest force; both reactions go into the fluid, as each body
spreads its own forces.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ._jit import njit
from .errors import SolverInputError

CELLS = 3.0  # the repulsion's reach, in grid cells: beyond the two 4-point kernels' overlap (2h)


@njit(cache=True)
def _maybe_near(points, occupied, origin, inv_cell):
    """Whether any point lies within two buckets of one that holds a wall marker: false means every
    point is further than the reach (one bucket) from every wall marker, whatever the rounding of the
    bucket indices, and nothing is pushed."""
    nbx, nby = occupied.shape
    for k in range(points.shape[0]):
        i = int(np.floor((points[k, 0] - origin[0]) * inv_cell))
        j = int(np.floor((points[k, 1] - origin[1]) * inv_cell))
        for a in range(max(i - 2, 0), min(i + 3, nbx)):
            for b in range(max(j - 2, 0), min(j + 3, nby)):
                if occupied[a, b]:
                    return True
    return False


@njit(cache=True)
def push_apart(a, b, forces_a, forces_b, reach, strength):
    """The repulsion between the markers of two elastic bodies, added to both bodies' forces; returns
    (markers of a pushed, markers of b pushed). Apart by more than the reach (their bounding boxes),
    it reads each marker once and changes nothing."""
    lo_a0, lo_a1, hi_a0, hi_a1 = a[:, 0].min(), a[:, 1].min(), a[:, 0].max(), a[:, 1].max()
    if (b[:, 0].max() < lo_a0 - reach or b[:, 0].min() > hi_a0 + reach or b[:, 1].max() < lo_a1 - reach
            or b[:, 1].min() > hi_a1 + reach):
        return 0, 0
    scale_a = strength * np.abs(forces_a).max()
    scale_b = strength * np.abs(forces_b).max()
    pushed_a = _push_from(a, b, forces_a, reach, scale_a)
    pushed_b = _push_from(b, a, forces_b, reach, scale_b)
    return pushed_a, pushed_b


@njit(cache=True)
def _push_from(points, others, forces, reach, scale):
    pushed = 0
    for k in range(points.shape[0]):
        best, nearest = reach * reach, -1
        for m in range(others.shape[0]):
            dx, dy = points[k, 0] - others[m, 0], points[k, 1] - others[m, 1]
            d2 = dx * dx + dy * dy
            if d2 < best:
                best, nearest = d2, m
        if nearest >= 0 and best > 0.0:
            d = np.sqrt(best)
            push = scale * (1.0 - d / reach) ** 2 / d
            forces[k, 0] += push * (points[k, 0] - others[nearest, 0])
            forces[k, 1] += push * (points[k, 1] - others[nearest, 1])
            pushed += 1
    return pushed


class Contact:
    """The repulsion of the rigid markers `walls` ((n, 2), fixed) on bodies' markers, grid spacing h."""

    def __init__(self, walls: np.ndarray, h: float, strength: float, cells: float = CELLS) -> None:
        if not (np.isfinite(strength) and strength > 0):
            raise SolverInputError(f"contact: the strength must be positive, got {strength!r}")
        self.walls = np.ascontiguousarray(walls, dtype=np.float64)
        self.tree = cKDTree(self.walls)
        self.reach = float(cells) * h
        self.strength = float(strength)
        # buckets of the reach's size that hold a wall marker (one cell of margin round the walls): a
        # step far from every wall skips the tree's query, which cost more than the bell's own forces
        self._origin = self.walls.min(axis=0) - self.reach
        self._inv_cell = 1.0 / self.reach
        cells = np.floor((self.walls - self._origin) * self._inv_cell).astype(np.int64)
        self._occupied = np.zeros(tuple(cells.max(axis=0) + 2), dtype=np.bool_)
        self._occupied[cells[:, 0], cells[:, 1]] = True

    def add(self, points: np.ndarray, forces: np.ndarray) -> int:
        """Add the repulsion to `forces` (n, 2) of markers at `points`; returns how many were pushed."""
        if not _maybe_near(points, self._occupied, self._origin, self._inv_cell):
            return 0
        d, nearest = self.tree.query(points, distance_upper_bound=self.reach)
        near = np.flatnonzero(np.isfinite(d) & (d > 0.0))
        if len(near) == 0:
            return 0
        normal = (points[near] - self.walls[nearest[near]]) / d[near, None]
        push = self.strength * np.abs(forces).max() * (1.0 - d[near] / self.reach) ** 2
        forces[near] += push[:, None] * normal
        return len(near)
