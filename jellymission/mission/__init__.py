"""Missions: the mission file's schema, the world a mission builds, the run loop, its outputs and its rerun recording.

The names below load their modules on first use: `jellymission schema` reads the schema without loading
the solver."""

from ..lazy import lazy_names

_WHERE = {"Mission": ".mission", "MissionError": ".mission", "MissionSpec": ".schema", "json_schema": ".schema"}
__all__ = sorted(_WHERE)

__getattr__ = lazy_names(__name__, _WHERE)
