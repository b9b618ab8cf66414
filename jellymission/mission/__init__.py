"""Missions: the mission file's schema, the world a mission builds, the run loop, its outputs and its rerun recording.

The names below load their modules on first use: `jellymission schema` reads the schema without loading
the solver."""

from importlib import import_module

_WHERE = {"Mission": ".mission", "MissionError": ".mission", "MissionSpec": ".schema", "json_schema": ".schema"}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = globals()[name] = getattr(import_module(_WHERE[name], __name__), name)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
