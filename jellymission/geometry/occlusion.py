"""Kernel: which sight lines from one eye to many targets are cut by a set of boundary segments."""

from __future__ import annotations

import numpy as np

# Rows per block: keeps the (rows x segments) work arrays within a few MB.
BLOCK = 256
# A hit this close to the target (as a fraction of the sight line) is the target's own surface.
END_TOLERANCE = 1e-9


def hidden(
    eye: np.ndarray,
    targets: np.ndarray,
    segments: np.ndarray,
    own: np.ndarray | None = None,
) -> np.ndarray:
    """(m,) bool: True where the segment eye -> targets[i] crosses segments[j] before reaching the target.

    `segments` is (k, 2, 2). `own` (m, 2) lists, per target, up to two segment indices to ignore
    (the edges the target sits on; -1 for none), so that a marker is not hidden by its own edges.
    """
    m = len(targets)
    out = np.zeros(m, dtype=bool)
    if m == 0 or len(segments) == 0:
        return out
    a = segments[:, 0, :]
    q = segments[:, 1, :] - a
    w = a - eye  # (k, 2)
    index = np.arange(len(segments))
    for lo in range(0, m, BLOCK):
        r = targets[lo:lo + BLOCK] - eye  # (b, 2)
        denom = r[:, :1] * q[:, 1] - r[:, 1:] * q[:, 0]  # r x q, (b, k)
        wq = w[:, 0] * q[:, 1] - w[:, 1] * q[:, 0]  # (k,)
        wr = w[:, 0] * r[:, 1:] - w[:, 1] * r[:, :1]  # (b, k)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = wq / denom
            u = wr / denom
        hit = (denom != 0.0) & (s >= 0.0) & (s < 1.0 - END_TOLERANCE) & (u >= 0.0) & (u <= 1.0)
        if own is not None:
            mine = own[lo:lo + BLOCK]
            hit &= (index != mine[:, :1]) & (index != mine[:, 1:])
        out[lo:lo + BLOCK] = hit.any(axis=1)
    return out
