"""The safety of an output folder: one writer at a time, an --out checked before any work, checkpoints
and single files that a damaged copy cannot poison, and SIGTERM treated as Ctrl-C.

What it guarantees, and the limits of each guarantee:

- `hold(out, what)` takes an exclusive `fcntl.flock` on `out/.lock` (or a lock path the caller names)
  without waiting; a second holder gets `FolderBusy`, one line naming the folder and the holder's pid,
  and nothing in the folder changes. The kernel drops a flock when its holder dies, even by SIGKILL,
  so a stale lock file never blocks. The lock is advisory: it stops only processes that also call
  `hold`. It is local: over NFS, Linux emulates flock with byte-range locks that the server may or
  may not honour across clients, and a pid from another host means nothing here, so two machines
  writing one NFS folder are not reliably stopped. The lock file is never deleted (deleting it would
  let a newcomer lock a fresh inode while the holder keeps the old one).
- `check_out(path)` raises a `ConfigError` before any work when --out cannot be used (a file where a
  folder is wanted or the reverse, an ancestor that is a file, a folder that cannot be written) and
  creates nothing. It asks `os.access`, which root passes for any mode bit; a read-only mount still fails.
- `Checkpoints(folder)` writes generations that are whole or ignored: every file of a generation is
  fsynced and recorded (size, sha256) in `manifest-GGGGGGG.json`, which is written last; the generation
  before it is deleted only after that, so the newest and the previous generation always survive a
  crash, and `latest()` falls back past a damaged one (a truncated or bit-flipped file) with a warning.
- `write_verified`/`read_verified`: the same checksum for a single file, in a `sha256sum`-format
  sidecar (`NAME.sha256`), so a damaged result reads as missing and its caller makes it again.
- `terminate_as_interrupt()` makes SIGTERM (what `kill`, batch schedulers and container stops send)
  raise `Terminated`, a KeyboardInterrupt, so every Ctrl-C path (checkpoint, resume hint) runs too.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import re
import shutil
import signal
import socket
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Literal, NamedTuple

from .errors import ConfigError
from .files import write_bytes, write_text

LOCK = ".lock"
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what shells report for Ctrl-C
EXIT_TERMINATED = 128 + signal.SIGTERM  # 143
# the exit status of every command (docs/outputs-reference.md)
EXIT_CODES = {
    0: "done (for run: whatever the status, including period_limit and left_box)",
    1: "the fluid blew up (run, swim, ...: one 'error:' line says when), or stdout was closed early (a pipe into head)",
    2: "bad input or an unusable --out: one 'error: field.path: message' line per problem; nothing was written",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C): what was done stays; the line on stderr says how to continue",
    EXIT_TERMINATED: "terminated (SIGTERM), the same as Ctrl-C",
}
_CHUNK = 1 << 20


class FolderBusy(ConfigError):
    """Another process holds the folder's lock (exit code 2, like bad input: nothing was done)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, delivered as an interrupt so that whatever handles Ctrl-C handles it too."""


def default_warn(line: str) -> None:
    print(f"warning: {line}", file=sys.stderr)


# --- one writer per folder -----------------------------------------------------------------------
@contextmanager
def hold(out: Path, what: str, lock: Path | None = None) -> Iterator[Path]:
    """Hold `lock` (default `out/.lock`, creating `out`) for the life of the block; `what` (the command)
    is recorded with the pid for whoever is refused. Raises FolderBusy if another process holds it;
    a second `hold` on the same folder in the same process is refused as well (flock is per open file)."""
    out = Path(out)
    lock = out / LOCK if lock is None else Path(lock)
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)  # not inherited by spawned workers (PEP 446)
    except OSError as e:
        raise ConfigError(f"--out {out}: cannot open the lock {lock} ({e.strerror})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):  # e.g. ENOLCK: NFS without a lock daemon
                raise ConfigError(f"--out {out}: cannot lock {lock} ({e.strerror})") from None
            raise FolderBusy(f"--out {out} is in use by {_holder(fd)}; wait for it to end or use another --out") from None
        os.ftruncate(fd, 0)
        os.write(fd, (json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "command": what}) + "\n").encode())
        try:
            yield lock
        finally:
            os.ftruncate(fd, 0)  # an empty lock file reads as "nobody", even before the flock is dropped
    finally:
        os.close(fd)


def _holder(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0))
        here = "" if info["host"] == socket.gethostname() else f" on {info['host']}"
        return f"pid {info['pid']}{here} ({info['command']})"
    except (OSError, ValueError, KeyError, TypeError):  # the holder has locked but not yet written itself
        return "another process (pid not yet recorded)"


# --- an --out that can be used -------------------------------------------------------------------
def check_out(path: Path, field: str = "--out", kind: Literal["folder", "file"] = "folder") -> Path:
    """`path` as given, if it is (or can be created as) a writable folder (kind="folder") or a file
    written by rename, i.e. not a folder, in a writable folder (kind="file"); else a one-line ConfigError."""
    path = Path(path)
    if kind == "folder" and path.exists() and not path.is_dir():
        raise ConfigError(f"{field} {path}: exists and is not a folder")
    if kind == "file" and path.is_dir():
        raise ConfigError(f"{field} {path}: is a folder, a file is wanted")
    # the nearest folder that exists is the one that must let us create (or, if it is `path`, write) entries
    start = path if kind == "folder" else path.parent
    existing = next(p for p in (start, *start.parents) if p.exists())  # "." or "/" at the latest
    if not existing.is_dir():
        raise ConfigError(f"{field} {path}: cannot be created, {existing} is a file")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ConfigError(f"{field} {path}: {existing} is not writable")
    return path


# --- checksums ------------------------------------------------------------------------------------
def sha256_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(_CHUNK):
            digest.update(block)
    return digest.hexdigest()


def file_damage(path: Path, size: int, sha256: str) -> str | None:
    """None if `path` has this size and sha256, else what is wrong with it (a few words)."""
    path = Path(path)
    try:
        actual = path.stat().st_size
        if actual != size:
            return f"{path.name} is {actual} bytes, {size} expected"
        if sha256_file(path) != sha256:
            return f"{path.name} does not match its sha256"
    except FileNotFoundError:
        return f"{path.name} is missing"
    except OSError as e:
        return f"{path.name} is unreadable ({e.strerror})"
    return None


def _sidecar(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def write_verified(path: Path, data: bytes) -> None:
    """Write `path` atomically, then its sidecar: a crash between the two leaves a file that reads as damaged."""
    path = Path(path)
    write_bytes(path, data)
    write_text(_sidecar(path), f"{hashlib.sha256(data).hexdigest()}  {path.name}\n")


def read_verified(path: Path) -> bytes | None:
    """The bytes of `path` if they match its sidecar; None if either is missing or they differ."""
    path = Path(path)
    try:
        data = path.read_bytes()
        recorded = _sidecar(path).read_text().split()[0]
    except (OSError, ValueError, IndexError):
        return None
    return data if hashlib.sha256(data).hexdigest() == recorded else None


def stored_case(out: Path, key: str) -> dict | None:
    """A study's finished case (OUT/cases/KEY.json, verified), or None if it must be run: missing, or
    damaged (one warning line; it is then run again)."""
    path = Path(out) / "cases" / f"{key}.json"
    data = read_verified(path)
    if data is None and path.exists():
        default_warn(f"{path} is damaged or unrecorded (no matching {path.name}.sha256); running case {key} again")
    return None if data is None else json.loads(data)


# --- checkpoint generations -----------------------------------------------------------------------
class Checkpoint(NamedTuple):
    generation: int
    meta: dict
    paths: dict[str, Path]  # every file of the generation, by its name inside the generation folder


_MANIFEST = re.compile(r"manifest-(\d{7})\.json")
_GENERATION = re.compile(r"(?:\.partial-)?(\d{7})")


class Checkpoints:
    """Generations in `folder`: generation G is the folder `GGGGGGG/` and `manifest-GGGGGGG.json`.
    The class owns those names (and `.partial-GGGGGGG/`) at the top of `folder` and nothing else there."""

    def __init__(self, folder: Path, warn: Callable[[str], None] = default_warn):
        self.folder = Path(folder)
        self.warn = warn

    def _dir(self, generation: int) -> Path:
        return self.folder / f"{generation:07d}"

    def _manifest(self, generation: int) -> Path:
        return self.folder / f"manifest-{generation:07d}.json"

    def generations(self) -> list[int]:
        """Generations with a manifest, newest first (whether their files are sound or not)."""
        if not self.folder.is_dir():
            return []
        found = (_MANIFEST.fullmatch(p.name) for p in self.folder.iterdir())
        return sorted((int(m[1]) for m in found if m), reverse=True)

    def write(self, generation: int, files: dict[str, Callable[[Path], None]], meta: dict) -> Path:
        """Call each writer with the path to write (it may write companions beside it, e.g. NAME.swimmer.npz);
        record every file's size and sha256 in the manifest, written last; then keep only this generation
        and the newest one before it. A writer that raises leaves the earlier generations as they were."""
        if generation < 0 or any("/" in name or name.startswith(".") or not name for name in files):
            raise ValueError(f"bad checkpoint generation {generation} or file names {list(files)}")
        self.folder.mkdir(parents=True, exist_ok=True)
        # written in a private folder, so a writer killed midway leaves nothing `latest` could mistake for data
        partial = self.folder / f".partial-{generation:07d}"
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir()
        try:
            for name, writer in files.items():
                writer(partial / name)
            recorded = {}
            for path in sorted(p for p in partial.iterdir() if p.is_file()):
                _fsync(path)
                os.chmod(path, 0o644)
                recorded[path.name] = {"size": path.stat().st_size, "sha256": sha256_file(path)}
            _fsync(partial)
            # rewriting a generation (after resuming from an older one): its old manifest goes first
            self._manifest(generation).unlink(missing_ok=True)
            shutil.rmtree(self._dir(generation), ignore_errors=True)
            os.replace(partial, self._dir(generation))
            _fsync(self.folder)
        except BaseException:
            shutil.rmtree(partial, ignore_errors=True)
            raise
        write_text(self._manifest(generation),
                     json.dumps({"generation": generation, "meta": meta, "files": recorded}, indent=1) + "\n")
        _fsync(self.folder)  # the manifest is on disk before the generation it supersedes is deleted
        self._prune(keep={generation, *[g for g in self.generations() if g < generation][:1]})
        return self._manifest(generation)

    def _prune(self, keep: set[int]) -> None:
        # generations newer than the one just written belong to a run abandoned by a resume: they go too
        for entry in self.folder.iterdir():
            m = _MANIFEST.fullmatch(entry.name)
            if m and int(m[1]) not in keep:
                entry.unlink(missing_ok=True)  # the manifest before its files: never a manifest without them
        for entry in self.folder.iterdir():
            m = _GENERATION.fullmatch(entry.name)
            if m and entry.is_dir() and int(m[1]) not in keep:
                shutil.rmtree(entry, ignore_errors=True)

    def latest(self, verify: bool = True) -> Checkpoint | None:
        """The newest generation whose manifest reads and whose files match it (sha256 too, if `verify`);
        warns in one line if it had to pass damaged ones. None if there is no generation at all;
        a one-line ConfigError if there are some but none is sound."""
        damaged = []
        for g in self.generations():
            problem, checkpoint = self._check(g, verify)
            if problem is None:
                if damaged:
                    self.warn(f"{self.folder}: checkpoint {'; '.join(damaged)}; resuming from generation {g}")
                return checkpoint
            damaged.append(f"generation {g} is damaged ({problem})")
        if damaged:
            raise ConfigError(f"--resume: every checkpoint in {self.folder} is damaged: {'; '.join(damaged)}; "
                              "remove the folder to start afresh")
        return None

    def _check(self, generation: int, verify: bool) -> tuple[str | None, Checkpoint | None]:
        try:
            manifest = json.loads(self._manifest(generation).read_text())
            meta, files = manifest["meta"], manifest["files"]
            if manifest["generation"] != generation or not isinstance(files, dict) or not files:
                raise ValueError
            paths = {name: self._dir(generation) / name for name in files}
            for name, info in files.items():
                path = paths[name]
                if verify:
                    problem = file_damage(path, int(info["size"]), str(info["sha256"]))
                elif not path.is_file() or path.stat().st_size != int(info["size"]):
                    problem = f"{name} is missing or of the wrong size"
                else:
                    problem = None
                if problem:
                    return problem, None
        except (OSError, ValueError, KeyError, TypeError):
            return "its manifest is unreadable", None
        return None, Checkpoint(generation, meta, paths)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


# --- SIGTERM as Ctrl-C ----------------------------------------------------------------------------
@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises Terminated; the previous handler is restored on exit.
    Main thread only (Python runs signal handlers there; signal.signal raises ValueError elsewhere)."""

    def interrupt(signum, frame):
        raise Terminated(f"terminated by signal {signal.Signals(signum).name}")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def exit_code(exc: BaseException) -> int:
    """The exit status for an interrupted command: 143 for SIGTERM, 130 for Ctrl-C."""
    return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
