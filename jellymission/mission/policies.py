"""Controllers by name (the mission's `policy:`): the heading rule here, learned policies from
jellymission.learning when that package is present (looked up lazily, so no change is needed here once it lands)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..planning.controller import Controller
from ..planning.heading import HeadingController

BUILT_IN = ("heading",)


def _learned_loader():
    try:
        from ..learning.policies import load_controller
    except ModuleNotFoundError as e:
        if e.name in ("jellymission.learning", "jellymission.learning.policies"):
            return None
        raise
    return load_controller


def resolve(spec: str, base_dir: Path, sensor: str | None = None) -> Controller:
    """The controller `spec` names; a ConfigError 'policy: ...' when it names none, or when a learned
    policy was trained on another sensor than the swimmer's."""
    if spec == "heading":
        return HeadingController()
    load_controller = _learned_loader()
    if load_controller is None:
        what = "a learned policy file" if spec.endswith(".pt") else f"unknown policy {spec!r}"
        raise ConfigError(f"policy: {what}; this installation has only {', '.join(BUILT_IN)} "
                          "(learned policies come with jellymission.learning)")
    try:
        controller = load_controller(spec, base_dir, sensor)
    except (ConfigError, ValueError, OSError, KeyError) as e:
        message = " ".join(str(e).split()).removeprefix("policy: ")
        raise ConfigError(f"policy: {message}") from None
    return controller
