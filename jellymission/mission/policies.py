"""Controllers by name (the mission's `policy:`): the heading rule, or a learned policy (a shipped
name or a .pt file) through jellymission.learning, checked against the swimmer's sensor."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..learning.policies import load_controller
from ..planning.controller import Controller
from ..planning.heading import HeadingController


def resolve(spec: str, base_dir: Path, sensor: str | None = None) -> Controller:
    """The controller `spec` names; a ConfigError 'policy: ...' when it names none, or when a learned
    policy was trained on another sensor than the swimmer's."""
    if spec == "heading":
        return HeadingController()
    try:
        return load_controller(spec, base_dir, sensor)
    except (ConfigError, ValueError, OSError, KeyError) as e:
        message = " ".join(str(e).split()).removeprefix("policy: ")
        raise ConfigError(f"policy: {message}") from None
