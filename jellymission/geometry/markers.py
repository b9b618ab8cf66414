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
    outline: np.ndarray  # (e, 2, 2) the exact straight pieces of every boundary line
    own: np.ndarray  # (n, 2) int64 outline pieces each marker lies on (two at a vertex, else -1 second)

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
        return Markers(np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2), np.int64), empty, spacing,
                       np.zeros((0, 2, 2)), np.zeros((0, 2), np.int64))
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
    outline, own = _outline(geoms, line, local * step[line], closed)
    return Markers(points, weights, edges, line, float(spacing), outline, own)


def _outline(geoms: np.ndarray, line: np.ndarray, along: np.ndarray, closed: np.ndarray):
    """The straight pieces of every line, and for each marker (at distance `along` on its line) the
    pieces it lies on, so that occlusion tests can ignore a marker's own surface."""
    pieces, own = [], np.full((len(line), 2), -1, dtype=np.int64)
    offset = 0
    for number, geom in enumerate(geoms):
        xy = shapely.get_coordinates(geom)
        count = len(xy) - 1
        pieces.append(np.stack([xy[:-1], xy[1:]], axis=1))
        cumulative = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
        mine = np.flatnonzero(line == number)
        where = along[mine]
        piece = np.clip(np.searchsorted(cumulative, where, side="right") - 1, 0, count - 1)
        # Within rounding of a vertex the marker also lies on the neighbouring piece.
        tolerance = 1e-9 * max(cumulative[-1], 1.0)
        before = np.abs(where - cumulative[piece]) <= tolerance
        after = np.abs(where - cumulative[piece + 1]) <= tolerance
        second = np.full(len(mine), -1, dtype=np.int64)
        second[before] = piece[before] - 1
        second[after] = piece[after] + 1
        if closed[number]:
            second[(second == -1) & before] = count - 1
            second[second == count] = 0
        else:
            second[(second < 0) | (second >= count)] = -1
        own[mine, 0] = offset + piece
        own[mine, 1] = np.where(second >= 0, offset + second, -1)
        offset += count
    return np.concatenate(pieces), own
