"""The final map of a run as a PNG."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..files import write_bytes


def map_png(path: Path, world, track: np.ndarray, seen_points: np.ndarray, start, target, title: str,
            preview: bool) -> Path:
    """The world's boundary (grey where unseen), the part the swimmer saw (blue), its track (red), start and target:
    each with its legend entry."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.4, 6))
    for i, line in enumerate(world.boundary_lines):
        xy = np.asarray(line.coords)
        ax.plot(xy[:, 0], xy[:, 1], color="0.6", lw=1.2, zorder=1, label="unseen boundary" if i == 0 else None)
    if len(seen_points):
        ax.scatter(seen_points[:, 0], seen_points[:, 1], s=1.5, color="tab:blue", zorder=2, label="seen boundary")
    ax.plot(track[:, 0], track[:, 1], color="tab:red", lw=1.2, zorder=3, label="trajectory")
    ax.plot(*start, "o", color="tab:green", ms=6, zorder=4, label="start")
    if target is not None:
        ax.plot(*target, "*", color="gold", mec="k", ms=12, zorder=4, label="target")
    xmin, ymin, xmax, ymax = world.domain
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title + ("\n(kinematic preview: no fluid)" if preview else ""), fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, borderaxespad=0)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight")  # the legend sits outside the axes
    plt.close(fig)
    return write_bytes(path, buffer.getvalue())
