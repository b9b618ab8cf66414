"""The planner's path as mpc, the route state and the model world read it."""

from __future__ import annotations

import numpy as np


class Polyline:
    """A polyline with arc length: projection of points onto it and the point at an arc length."""

    def __init__(self, points: np.ndarray):
        self.points = np.asarray(points, dtype=float)
        self.segments = np.diff(self.points, axis=0)
        self.lengths = np.hypot(*self.segments.T)
        self.start = np.concatenate([[0.0], np.cumsum(self.lengths)])

    def project(self, x: np.ndarray, low=-np.inf, high=np.inf) -> tuple[np.ndarray, np.ndarray]:
        """Arc length of the nearest point of the path to each of x (n, 2), among the segments that start
        before `high` and end after `low` (scalars or one per point), and the distance to it. The window
        keeps a projection from jumping to a later part of a path that bends round an obstacle."""
        low, high = np.broadcast_to(low, len(x))[:, None], np.broadcast_to(high, len(x))[:, None]
        usable = (self.start[None, :-1] <= high) & (self.start[None, 1:] >= low)
        usable[~usable.any(axis=1)] = True
        length = np.maximum(self.lengths, 1e-12)
        rel = x[:, None, :] - self.points[None, :-1]
        t = np.clip(np.sum(rel * self.segments[None], axis=2) / length**2, 0.0, 1.0)
        gap = np.hypot(*(rel - t[..., None] * self.segments[None]).transpose(2, 0, 1))
        best = np.argmin(np.where(usable, gap, np.inf), axis=1)
        rows = np.arange(len(x))
        return self.start[best] + t[rows, best] * self.lengths[best], gap[rows, best]

    def at(self, s: np.ndarray) -> np.ndarray:
        s = np.clip(s, 0.0, self.start[-1])
        i = np.clip(np.searchsorted(self.start, s, side="right") - 1, 0, len(self.segments) - 1)
        t = (s - self.start[i]) / np.maximum(self.lengths[i], 1e-12)
        return self.points[i] + t[:, None] * self.segments[i]


def gap_to_segment(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from `point` to each segment a -> b ((n, 2) each)."""
    ab = b - a
    t = np.clip(np.sum((point - a) * ab, axis=1) / np.maximum(np.sum(ab**2, axis=1), 1e-24), 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * ab - point).T)
