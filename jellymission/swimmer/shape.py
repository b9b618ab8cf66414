"""The bell's shape: the authors' half-ellipse arc (module swimmer.bell says why this arc) and its
markers on a grid of spacing h, in the body frame and placed in the world. Numpy only, so that a mission
is checked (the bell inside the box and clear of the walls, its marker count for the estimate) without
loading the solver."""

from __future__ import annotations

import numpy as np

SEMI_A = 0.05
SEMI_B = 0.075
CUT = -0.025
DS_REF = 0.0015625
HALF_SEGMENTS_REF = 79


def _ellipse_arc() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A fine polyline of the bell from the left tip over the apex to the right tip, and its arc length."""
    theta_tip = np.arcsin(CUT / SEMI_B)  # right tip angle, below the centre
    theta = np.linspace(np.pi - theta_tip, theta_tip, 40001)
    x, y = SEMI_A * np.cos(theta), SEMI_B * np.sin(theta)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    return x, y, s


def marker_spacing(h: float) -> tuple[float, int]:
    """Arc spacing ds <= h/2 and markers per half (apex excluded) that span the authors' half arc."""
    n_half = int(np.ceil(HALF_SEGMENTS_REF * DS_REF / (h / 2) - 1e-9))
    return HALF_SEGMENTS_REF * DS_REF / n_half, n_half


def body_frame_points(h: float) -> np.ndarray:
    """Bell markers for grid spacing h, evenly spaced along the authors' arc from the apex."""
    x, y, s = _ellipse_arc()
    ds, n_half = marker_spacing(h)
    target = s[-1] / 2 + ds * np.arange(-n_half, n_half + 1)
    return np.c_[np.interp(target, s, x), np.interp(target, s, y)]


def place(points: np.ndarray, centre: np.ndarray, heading: float) -> np.ndarray:
    """Rotate body-frame points so the axis (+y) points along `heading` (radians, from +x), then shift
    so that the mass centre (mean of the markers) lands on `centre`."""
    rot = heading - np.pi / 2
    c, s = np.cos(rot), np.sin(rot)
    p = points - points.mean(axis=0)
    return np.c_[c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]] + np.asarray(centre, float)
