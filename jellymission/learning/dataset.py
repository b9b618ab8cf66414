"""The HDF5 dataset of a campaign: one group of raw ROW_FIELDS rows per episode, written whole and atomically.

Layout: /episodes/NNNNNN/rows is a (K, 18) float64 array, row 0 from record_now() and row k the end
of decision k; the group's attributes hold the episode's world (JSON), why it ended and its wall
time; the file's attributes hold the campaign file's text, the stepping preset with its resolved
coupling and dt, the grid, the seed and package versions.

Rows are float64. Positions are O(1) and move 1e-3 to 1e-2 per decision; float32 (7 digits) would
put a relative error of about 1e-4 on the per-decision velocity and 1e-3 on the axis rotation
Omega, which is itself 1e-3 rad per decision. Keeping float64 costs 144 bytes a decision (gzip
takes some back), so 10k decisions are about 1.5 MB, well under the 20 MB the repository allows,
and the rows the solver made are the rows learning reads, bit for bit.

A finished episode is first written to its own file in OUT.parts/ under a temporary name and
renamed, so a SIGKILL at any moment leaves every finished episode exactly once and no half file.
The rows carry HDF5's Fletcher-32 checksum, so a part damaged later (a full disk, a dying machine)
reads as damaged: `finished` drops it and the campaign runs that episode again.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from ..errors import ConfigError
from ..files import write_with
from ..swimmer.swimmer import ROW_FIELDS


@dataclass
class Episode:
    index: int
    rows: np.ndarray  # (K, len(ROW_FIELDS)) float64
    world: dict
    end: str


@dataclass
class Dataset:
    attrs: dict
    episodes: list[Episode] = field(default_factory=list)

    @property
    def decisions(self) -> int:
        return sum(len(e.rows) - 1 for e in self.episodes)


def parts_dir(out: Path) -> Path:
    return Path(str(out) + ".parts")


def _part_name(index: int) -> str:
    return f"episode_{index:06d}.h5"


def _write_group(group: h5py.Group, result: dict) -> None:
    group.create_dataset("rows", data=np.asarray(result["rows"], np.float64), compression="gzip", shuffle=True,
                         fletcher32=True)
    group.attrs["index"] = int(result["index"])
    group.attrs["world"] = json.dumps(result["world"])
    group.attrs["kind"] = result["world"]["kind"]
    group.attrs["end"] = result["end"]
    group.attrs["min_gap"] = float(result["min_gap"])
    group.attrs["seconds"] = float(result["seconds"])
    group.attrs["identity"] = result["identity"]


def _h5(write):
    def into(fh) -> None:
        with h5py.File(fh, "w") as f:
            write(f)
    return into


def write_part(parts: Path, result: dict) -> Path:
    """Write one finished episode to parts/episode_NNNNNN.h5, atomically."""
    return write_with(parts / _part_name(result["index"]), _h5(lambda f: _write_group(f.create_group("episode"), result)))


def _read_group(group: h5py.Group) -> dict:
    a = group.attrs
    return {"index": int(a["index"]), "rows": group["rows"][()], "world": json.loads(a["world"]), "end": str(a["end"]),
            "min_gap": float(a["min_gap"]), "seconds": float(a["seconds"]), "identity": str(a["identity"])}


def finished(parts: Path, identity: str) -> dict[int, int]:
    """{episode index: decisions} of the parts on disk; parts of another campaign are refused."""
    for stale in parts.glob(".*.tmp"):  # a write cut short by a kill: never renamed, so never counted
        stale.unlink(missing_ok=True)
    found = {}
    for path in sorted(parts.glob("episode_*.h5")):
        try:
            with h5py.File(path, "r") as f:
                result = _read_group(f["episode"])  # reads the rows whole: their checksum is verified
        except (OSError, KeyError, ValueError) as e:
            print(f"warning: {path} is damaged ({type(e).__name__}); its episode runs again", file=sys.stderr)
            path.unlink()
            continue
        if result["identity"] != identity:
            raise ConfigError(f"out: {parts} holds episodes of another campaign (identity "
                              f"{result['identity']}, this file's is {identity}); use another --out")
        found[result["index"]] = len(result["rows"]) - 1
    return found


def unpack(out: Path, parts: Path, identity: str) -> int:
    """Write the episodes of an assembled dataset back as parts (those not there already), so that a campaign
    whose parts are gone, such as a committed dataset, can grow with --resume; returns how many it wrote.
    Episodes of another campaign are refused as finished() refuses them."""
    written = 0
    with h5py.File(out, "r") as f:
        for key in sorted(f["episodes"]):
            result = _read_group(f["episodes"][key])
            if result["identity"] != identity:
                raise ConfigError(f"out: {out} holds episodes of another campaign (identity {result['identity']}, "
                                  f"this file's is {identity}); use another --out")
            if not (parts / _part_name(result["index"])).exists():
                write_part(parts, result)
                written += 1
    return written


def assemble(parts: Path, out: Path, episodes: int, attrs: dict) -> None:
    """Gather parts 0..episodes-1 into one HDF5 file at `out` (temporary name, then renamed)."""
    missing = [i for i in range(episodes) if not (parts / _part_name(i)).exists()]
    if missing:
        raise ConfigError(f"out: episodes {missing[:5]}... are missing from {parts}")

    def write(f) -> None:
        for key, value in attrs.items():
            f.attrs[key] = value
        group = f.create_group("episodes")
        decisions = 0
        for i in range(episodes):
            with h5py.File(parts / _part_name(i), "r") as part:
                result = _read_group(part["episode"])
            _write_group(group.create_group(f"{i:06d}"), result)
            decisions += len(result["rows"]) - 1
        f.attrs["decisions"] = decisions

    write_with(out, _h5(write))


def load(path: str | Path) -> Dataset:
    """Every episode of a dataset file; a file that is not one is a ConfigError naming it."""
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except (OSError, FileNotFoundError) as e:
        raise ConfigError(f"{path}: not a readable HDF5 dataset ({e})") from None
    with f:
        if "episodes" not in f or "row_fields" not in f.attrs:
            raise ConfigError(f"{path}: not a jellymission dataset (no /episodes or row_fields)")
        if json.loads(f.attrs["row_fields"]) != list(ROW_FIELDS):
            raise ConfigError(f"{path}: row_fields differ from this version's ROW_FIELDS")
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}
        episodes = []
        for key in sorted(f["episodes"]):
            r = _read_group(f["episodes"][key])
            episodes.append(Episode(r["index"], r["rows"], r["world"], r["end"]))
    return Dataset(attrs, episodes)


def subset(source: str | Path, out: str | Path, indices: list[int]) -> None:
    """A smaller dataset of some episodes of `source`, with the same file attributes (for test samples)."""
    with h5py.File(source, "r") as f:
        attrs = dict(f.attrs)
        results = [_read_group(f["episodes"][f"{i:06d}"]) for i in indices]
    out = Path(out)
    with h5py.File(out, "w") as f:
        for key, value in attrs.items():
            f.attrs[key] = value
        f.attrs["subset_of"] = str(Path(source).name)
        group = f.create_group("episodes")
        for r in results:
            _write_group(group.create_group(f"{r['index']:06d}"), r)
        f.attrs["decisions"] = sum(len(r["rows"]) - 1 for r in results)
        f.attrs["episodes"] = len(results)
