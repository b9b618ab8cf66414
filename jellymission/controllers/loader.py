"""Controllers by name, as a mission's `policy:` and `jellymission evaluate` give them.

The controllers' modules (torch, the swimmer's state) load when a controller is loaded: `shipped_fits`
checks a mission's policy by its name and card without them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ConfigError, did_you_mean
from ..files import read_torch

if TYPE_CHECKING:
    from .base import Controller

SHIPPED_DIR = Path(__file__).parent / "shipped"
# shipped names -> files in SHIPPED_DIR. `force15` is the force15 policy of the sensor that feels walls:
# twenty layouts do not separate the two sensors (docs/history.md), and the lagrangian sum of a
# massless bell is minus its own muscle loads.
SHIPPED = {"force15": "force15-pressure_skin.pt", "baseline12": "baseline12.pt",
           "force15-lagrangian": "force15-lagrangian.pt", "force15-pressure_skin": "force15-pressure_skin.pt",
           "mpc": "mpc.pt", "mpc-walls": "mpc-walls.pt",
           "mpc-walls-exact": "mpc-walls-exact.pt", "route": "route.pt", "route-mpc-near": "route-mpc-near.pt",
           "route-arrive": "route-arrive.pt"}
NAMES = ("heading", *SHIPPED)


def load(spec: str, base_dir: Path | None = None, sensor: str | None = None) -> Controller:
    """The controller `spec` names: "heading", a shipped name (mpc, route, route-mpc-near, force15, ...), a .pt file
    (a policy, a route policy or a period map, relative to base_dir when given), or several policies joined by "+" (an
    ensemble). A spec that names none, or a force15 policy trained on another sensor than `sensor`, is
    one ConfigError "policy: ..."."""
    try:
        return _load(spec, base_dir, sensor)
    except ConfigError as e:
        raise ConfigError("policy: " + " ".join(str(e).split()).removeprefix("policy: ")) from None


def shipped_fits(spec: str, sensor: str | None = None) -> bool:
    """Whether `spec` is heading or a shipped controller that `load` would load for a swimmer with `sensor`,
    told from its name and its card (the .json beside its file, which says what the file holds) without
    loading it; a card that says no is load's ConfigError. False where only loading can tell: a .pt file
    (is it a policy?), an ensemble, a name that is none of these, a shipped file without its card."""
    if spec == "heading":
        return True
    if spec not in SHIPPED:
        return False
    path = _shipped_path(spec)
    try:
        card = json.loads(path.with_suffix(".json").read_text())
    except (OSError, ValueError):
        return False
    if card.get("state") == "force15" and sensor is not None and card.get("sensor") != sensor:
        raise ConfigError(f"policy: {path} was trained on the {card.get('sensor')} sensor, the swimmer has {sensor}")
    return True


def _shipped_path(spec: str) -> Path:
    path = SHIPPED_DIR / SHIPPED[spec]
    if not path.exists():
        raise ConfigError(f"policy: shipped controller {spec!r} is not in this installation ({path})")
    return path


def _load(spec: str, base_dir: Path | None, sensor: str | None) -> Controller:
    from .heading import HeadingController
    from .policy import EnsembleController, PolicyController

    if "+" in spec:
        members = [_load(part, base_dir, sensor) for part in spec.split("+")]
        if not all(isinstance(m, PolicyController) for m in members) or len(members) < 2:
            raise ConfigError(f"{spec!r}: an ensemble joins two or more learned policies with '+'")
        return EnsembleController(members, "+".join(m.name for m in members))
    if spec == "heading":
        return HeadingController()
    if spec in SHIPPED:
        controller = _load_file(_shipped_path(spec), sensor)
        controller.name = spec
        return controller
    path = Path(spec)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if path.suffix != ".pt":
        raise ConfigError(f"{spec!r} is neither heading, a shipped controller nor a .pt file"
                          f"{did_you_mean(spec, NAMES) or ';'} the names: {', '.join(NAMES)}")
    if not path.exists() and not Path(spec).is_absolute():
        where = "the mission file's folder" if base_dir is not None else "the working directory"
        raise ConfigError(f"{path}: no such file ({spec} is relative to {where}, {Path(base_dir or '.').resolve()})")
    return _load_file(path, sensor)


def _load_file(path: Path, sensor: str | None) -> Controller:
    """The controller a .pt file holds, by the format it declares."""
    from .mpc import load_mpc
    from .period_map import FORMAT as MAP_FORMAT
    from .policy import load_policy
    from .route import FORMAT as ROUTE_FORMAT
    from .route import load_route_policy

    kind = _format(path)
    if kind == MAP_FORMAT:
        return load_mpc(path)
    if kind == ROUTE_FORMAT:
        return load_route_policy(path)
    return load_policy(path, sensor)


def _format(path: Path) -> str | None:
    """The format a .pt file declares (None when it is not ours; load_policy then says why)."""
    try:
        payload = read_torch(path)
    except Exception:
        return None
    return payload.get("format") if isinstance(payload, dict) else None
