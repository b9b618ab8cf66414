"""The final map of a run as a PNG."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..files import write_bytes


def map_png(path: Path, world, tracks: list[np.ndarray], seen_points: np.ndarray, starts, targets, title: str,
            preview: bool) -> Path:
    """The world's boundary (grey where unseen), the part the swimmers saw (blue), each bell's track (red for one
    bell, a colour each in a team), the starts and targets: each with its legend entry."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.4, 6))
    for i, line in enumerate(world.boundary_lines):
        xy = np.asarray(line.coords)
        ax.plot(xy[:, 0], xy[:, 1], color="0.6", lw=1.2, zorder=1, label="unseen boundary" if i == 0 else None)
    if len(seen_points):
        ax.scatter(seen_points[:, 0], seen_points[:, 1], s=1.5, color="tab:blue", zorder=2, label="seen boundary")
    team = len(tracks) > 1
    # not blue (the seen boundary) nor green (the starts)
    colours = ["tab:red", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "black"]
    for k, track in enumerate(tracks):
        colour = colours[k % len(colours)] if team else "tab:red"
        ax.plot(track[:, 0], track[:, 1], color=colour, lw=1.2, zorder=3, label=f"bell {k}" if team else "trajectory")
    starts = np.atleast_2d(starts)
    ax.plot(starts[:, 0], starts[:, 1], "o", color="tab:green", mec="k" if team else "tab:green", ms=6, zorder=4,
            ls="none", label="starts" if team else "start")
    shown = np.unique([t for t in targets if t is not None], axis=0) if any(t is not None for t in targets) else []
    if len(shown):
        ax.plot(shown[:, 0], shown[:, 1], "*", color="gold", mec="k", ms=12, zorder=4, ls="none", label="target")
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
