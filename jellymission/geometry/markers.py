"""Boundary markers: points at a given spacing along every boundary line, with the edges that join them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry


@dataclass(frozen=True)
class Markers:
    points: np.ndarray  # (n, 2) float64
    weights: np.ndarray  # (n,) boundary length each marker stands for; sums to the total length
    edges: np.ndarray  # (k, 2) int64 marker indices of consecutive markers on one line
    line: np.ndarray  # (n,) int64 index of the boundary line each marker belongs to
    spacing: float

    @property
    def segments(self) -> np.ndarray:
        """(k, 2, 2) end points of every edge: the polyline the markers stand for."""
        return self.points[self.edges]


def sample(lines: Sequence[BaseGeometry], spacing: float) -> Markers:
    """Markers spaced at most `spacing` apart; closed lines get no duplicate at the seam."""
    if not spacing > 0.0:
        raise ValueError(f"marker spacing must be positive, got {spacing}")
    geoms = np.asarray(lines, dtype=object)
    if geoms.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Markers(np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2), np.int64), empty, spacing)
    length = shapely.length(geoms)
    closed = shapely.is_closed(geoms)
    # A closed line needs three markers to stay a ring; an open one needs its two ends.
    segments = np.maximum(np.ceil(length / spacing).astype(np.int64), np.where(closed, 3, 1))
    counts = np.where(closed, segments, segments + 1)
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    total = int(counts.sum())
    line = np.repeat(np.arange(len(geoms)), counts)
    local = np.arange(total) - starts[line]
    step = length / segments
    points = shapely.get_coordinates(shapely.line_interpolate_point(geoms[line], local * step[line]))

    weights = step[line].copy()
    is_end = ~closed[line] & ((local == 0) | (local == counts[line] - 1))
    weights[is_end] *= 0.5

    following = np.arange(1, total + 1)
    last = starts + counts - 1
    following[last] = np.where(closed, starts, -1)
    keep = following >= 0
    edges = np.stack([np.arange(total)[keep], following[keep]], axis=1)
    return Markers(points, weights, edges, line, float(spacing))
