"""Reading a mission file into plain data, safely: yaml.safe_load only, and nothing that can hang or
exhaust memory (binary files, huge files, deep nesting, aliases that expand without bound)."""

from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import ConfigError

MAX_BYTES = 1 << 20  # a mission file is a page of keys; a megabyte is far beyond any real one
# Nodes a document may hold once its aliases are expanded: a billion-laughs document is tiny on disk
# and blows up only when something walks it (validation, printing), so it is measured here first.
MAX_NODES = 100_000


class MissionFileError(ConfigError):
    """The file itself cannot be read as a mission: the message names the file."""


def read_document(path: str | Path) -> dict:
    """The mission file's top-level mapping, or a MissionFileError naming the file and the problem."""
    path = Path(path)
    where = str(path)
    try:
        if path.is_dir():
            raise MissionFileError(f"{where}: is a directory, not a mission file")
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise MissionFileError(f"{where}: {size} bytes is too large for a mission file (limit {MAX_BYTES})")
        raw = path.read_bytes()
    except OSError as e:
        raise MissionFileError(f"{where}: cannot read the file ({e.strerror or e})") from None
    if b"\x00" in raw:
        raise MissionFileError(f"{where}: a binary file, not a YAML mission")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise MissionFileError(f"{where}: not UTF-8 text, so not a YAML mission") from None
    if not text.strip() or all(not line.strip() or line.lstrip().startswith("#") for line in text.splitlines()):
        raise MissionFileError(f"{where}: empty file; a mission is a YAML mapping of keys (name, kind, ...)")
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise MissionFileError(f"{where}: not valid YAML{at}: {problem}") from None
    except RecursionError:
        raise MissionFileError(f"{where}: nested too deeply to be a mission file") from None
    _check_size(document, where)
    if not isinstance(document, dict):
        kind = "nothing" if document is None else f"a {type(document).__name__}"
        raise MissionFileError(f"{where}: the top level must be a mapping of mission keys, got {kind}")
    bad = [k for k in document if not isinstance(k, str)]
    if bad:
        raise MissionFileError(f"{where}: top-level keys must be strings, got {bad[0]!r}")
    return document


def _check_size(document, where: str) -> None:
    """Count nodes as if every alias were copied out; stop at the limit or at a cycle."""
    budget = MAX_NODES
    stack = [(document, ())]
    while stack:
        node, ancestors = stack.pop()
        budget -= 1
        if budget < 0:
            raise MissionFileError(f"{where}: the document expands to more than {MAX_NODES} values "
                                   "(YAML aliases that multiply); a mission needs no aliases")
        if isinstance(node, (dict, list)):
            if id(node) in ancestors:
                raise MissionFileError(f"{where}: a YAML alias refers to itself (a recursive document)")
            inner = (*ancestors, id(node))
            children = [*node.keys(), *node.values()] if isinstance(node, dict) else node
            stack.extend((child, inner) for child in children)
