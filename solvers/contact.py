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
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .errors import SolverInputError


class Contact:
    """The repulsion of the rigid markers `walls` ((n, 2), fixed) on bodies' markers, grid spacing h."""

    def __init__(self, walls: np.ndarray, h: float, strength: float, cells: float = 3.0) -> None:
        if not (np.isfinite(strength) and strength > 0):
            raise SolverInputError(f"contact: the strength must be positive, got {strength!r}")
        self.walls = np.ascontiguousarray(walls, dtype=np.float64)
        self.tree = cKDTree(self.walls)
        self.reach = float(cells) * h
        self.strength = float(strength)

    def add(self, points: np.ndarray, forces: np.ndarray) -> int:
        """Add the repulsion to `forces` (n, 2) of markers at `points`; returns how many were pushed."""
        d, nearest = self.tree.query(points, distance_upper_bound=self.reach)
        near = np.flatnonzero(np.isfinite(d) & (d > 0.0))
        if len(near) == 0:
            return 0
        normal = (points[near] - self.walls[nearest[near]]) / d[near, None]
        push = self.strength * np.abs(forces).max() * (1.0 - d[near] / self.reach) ** 2
        forces[near] += push[:, None] * normal
        return len(near)
