"""Writing a run's files atomically (a temporary name in the same folder, then a rename), and the
final map as a PNG: nothing a reader or a killed run can see half-written."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp makes its files private (0600); outputs are ordinary files, readable as the umask allows
FILE_MODE = 0o666 & ~_umask()


def _atomic(path: Path, write) -> Path:
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_bytes(path: Path, data: bytes) -> Path:
    return _atomic(path, lambda fh: fh.write(data))


def write_text(path: Path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, value) -> Path:
    return write_text(path, json.dumps(value, indent=1) + "\n")


def write_npz(path: Path, **arrays) -> Path:
    return _atomic(path, lambda fh: np.savez(fh, **arrays))


def write_npy(path: Path, array: np.ndarray) -> Path:
    return _atomic(path, lambda fh: np.save(fh, array))


def write_csv(path: Path, columns: dict[str, list]) -> Path:
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    names = list(columns)
    writer.writerow(names)
    for row in zip(*(columns[n] for n in names)):
        writer.writerow([_cell(v) for v in row])
    return write_text(path, text.getvalue())


def _cell(value) -> str:
    if isinstance(value, (float, np.floating)):
        return "" if not np.isfinite(value) else repr(float(value))
    return str(value)


def versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    found = {}
    for name in ("jellymission", "numpy", "scipy", "numba", "pyfftw", "shapely", "networkx", "pydantic",
                 "rerun-sdk", "matplotlib"):
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found


def map_png(path: Path, world, track: np.ndarray, seen_points: np.ndarray, start, target, title: str,
            preview: bool) -> Path:
    """The world's boundary (grey), the part the swimmer saw (blue), its track (red), start and target."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.4, 6))
    for line in world.boundary_lines:
        xy = np.asarray(line.coords)
        ax.plot(xy[:, 0], xy[:, 1], color="0.6", lw=1.2, zorder=1)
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
    fig.savefig(buffer, format="png", dpi=120)
    plt.close(fig)
    return write_bytes(path, buffer.getvalue())
