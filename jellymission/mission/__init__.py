"""Missions: the mission file's schema, the world a mission builds, the run loop, its outputs and its rerun recording."""

from .mission import Mission, MissionError
from .schema import MissionSpec, json_schema

__all__ = ["Mission", "MissionError", "MissionSpec", "json_schema"]
