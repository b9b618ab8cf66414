"""FFTW plans: measured once per machine, remembered as wisdom, carried in checkpoints.

FFTW_MEASURE times candidate algorithms and may pick different ones from run to run, and
different algorithms round differently. Importing the wisdom before planning makes every
process pick the same plan, so a run resumed from a checkpoint (which stores the wisdom it
was planned with) continues bit for bit. The machine-wide cache lives in
$JELLYMISSION_CACHE or ~/.cache/jellymission and is written atomically.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ._fftw import pyfftw

EFFORTS = {"estimate": "FFTW_ESTIMATE", "measure": "FFTW_MEASURE", "patient": "FFTW_PATIENT"}


def cache_root() -> Path:
    return Path(os.environ.get("JELLYMISSION_CACHE") or Path.home() / ".cache" / "jellymission")


def cache_file() -> Path:
    return cache_root() / "fftw-wisdom.npz"


def pack(wisdom: tuple[bytes, ...]) -> np.ndarray:
    """Wisdom as one uint8 array (lengths first) so it fits in an npz."""
    lengths = np.array([len(w) for w in wisdom], dtype=np.int64)
    return np.concatenate([lengths.view(np.uint8), np.frombuffer(b"".join(wisdom), dtype=np.uint8)])


def unpack(packed: np.ndarray) -> tuple[bytes, ...]:
    lengths = packed[:24].view(np.int64)
    raw = packed[24:].tobytes()
    cuts = np.concatenate([[0], np.cumsum(lengths)])
    return tuple(raw[a:b] for a, b in zip(cuts[:-1], cuts[1:]))


def load_cached() -> None:
    try:
        with np.load(cache_file()) as z:
            pyfftw.import_wisdom(unpack(z["wisdom"]))
    except (OSError, KeyError, ValueError):
        pass  # no cache yet, or a damaged one: plan afresh and overwrite it


def store_cached() -> None:
    path = cache_file()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, wisdom=pack(pyfftw.export_wisdom()))
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only home only costs the next process a re-measure


def flag(effort: str) -> str:
    try:
        return EFFORTS[effort]
    except KeyError:
        raise ValueError(f"fft effort: must be one of {sorted(EFFORTS)}, got {effort!r}") from None
