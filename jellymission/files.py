"""Writing files so that no reader and no killed process sees one half-written (a temporary name in the
same folder, fsync, then a rename), and the provenance every output records."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from pathlib import Path
from typing import IO, Callable, Iterable

import numpy as np

PACKAGES = ("jellymission", "numpy", "scipy", "numba", "pyfftw", "torch", "h5py", "shapely", "networkx", "pydantic",
            "rerun-sdk", "matplotlib")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp makes its files private (0600); outputs are ordinary files, readable as the umask allows
FILE_MODE = 0o666 & ~_umask()


def write_with(path: Path, write: Callable[[IO[bytes]], object]) -> Path:
    """Call write(file) on a temporary file beside `path`, then rename it to `path`: a killed process
    leaves the old file or the new one, never a mix."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w+b") as fh:  # readable too: h5py writes through a file object it also reads
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_bytes(path: Path, data: bytes) -> Path:
    return write_with(path, lambda fh: fh.write(data))


def torch_bytes(payload) -> bytes:
    """A payload of tensors and plain containers as torch.save writes it (loadable with weights_only=True)."""
    import torch

    buffer = io.BytesIO()
    torch.save(payload, buffer)
    return buffer.getvalue()


def write_torch(path: Path, payload) -> Path:
    """torch_bytes(payload) written atomically to `path`, its folder made if need be."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_bytes(path, torch_bytes(payload))


def write_text(path: Path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, value, indent: int | None = 1) -> Path:
    return write_text(path, json.dumps(value, indent=indent) + ("\n" if indent is not None else ""))


def write_npz(path: Path, **arrays) -> Path:
    return write_with(path, lambda fh: np.savez(fh, **arrays))


def write_npy(path: Path, array: np.ndarray) -> Path:
    return write_with(path, lambda fh: np.save(fh, array))


def write_csv(path: Path, columns: dict[str, list]) -> Path:
    """Columns of equal length as CSV; non-finite floats as empty cells, finite ones to the last bit."""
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


def versions(packages: Iterable[str] = PACKAGES) -> dict[str, str | None]:
    """The installed version of each package (None where it is missing), as every output records them."""
    from importlib.metadata import PackageNotFoundError, version

    found = {}
    for name in packages:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found


def read_format(path: Path, format: str, what: str) -> dict:
    """A torch file of our `format` (its "format" key), or one ConfigError "policy: PATH: ..." saying why not."""
    from .errors import ConfigError

    try:
        payload = read_torch(path)
    except FileNotFoundError:
        raise ConfigError(f"policy: {path}: no such file") from None
    except Exception:  # torch reports a bad or unsafe pickle in many ways; all mean "not such a file"
        raise ConfigError(f"policy: {path}: not a {what} file, {file_kind(path)}") from None
    if not isinstance(payload, dict) or payload.get("format") != format:
        found = payload.get("format") if isinstance(payload, dict) else None
        held = f"a {found} file" if isinstance(found, str) else \
            "a torch file without a jellymission format" if isinstance(payload, dict) else \
            f"a torch file holding a {type(payload).__name__}"
        raise ConfigError(f"policy: {path}: not a {format} file but {held}")
    return payload


def file_kind(path: Path) -> str:
    """What a file that torch could not read is, from its first bytes: for a message to its owner."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError as e:
        return f"unreadable ({e.strerror})"
    if not head:
        return "an empty file"
    signatures = {b"\x89HDF": "an HDF5 file (a dataset, for train or fit-map)", b"PK\x03\x04": "a zip archive",
                  b"\x80": "a pickle with objects that weights_only loading refuses", b"\x89PNG": "a PNG image"}
    for magic, kind in signatures.items():
        if head.startswith(magic):
            return kind
    try:
        first = head.decode("utf-8").strip().splitlines()[0][:40]
    except (UnicodeDecodeError, IndexError):
        return "binary data that is no torch file"
    return f"a text file (it begins {first!r})"


def read_torch(path: Path):
    """A torch file's payload, tensors and plain containers only (weights_only=True). Torch's own warnings
    (a file written with another pickle protocol, say) are silenced: the caller turns any failure into one
    line of its own."""
    import warnings

    import torch

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return torch.load(path, weights_only=True, map_location="cpu")
