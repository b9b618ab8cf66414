"""Recipes: how a policy or a period map is made, as a file (missions/recipes/*.yaml) that `train` and
`fit-map` read and the card records. A recipe names its datasets (relative to the file) and
settings, section by section; what it leaves out is the default (what the shipped policies use;
missions/recipes/paper.yaml has the paper's values):

    kind: policy                      # kind: map
    datasets: [../campaigns/shipped.h5]
    state: baseline12                 # map: the sections `map` (MapConfig) and `search` (Search)
    sensor: pressure_skin
    seed: 0
    augmentation: {relabels: 20}      # learning.settings.Augmentation
    reward: {done_distance: 0.1}      # swimmer.reward.RewardConstants
    sac: {gamma: 0.95}                # learning.settings.SACConfig

A route recipe (kind: route) trains the route-state policy in the period map's world (learning/dyna.py):
its datasets give the real histories, `map` the period map (a map file), `suite` and `families` the
courses, and its sections are `distil` (DistilConfig: the prior, the heading rule or mpc distilled),
`dyna` (DynaConfig), `rewards` (Rewards) and `sac` (RouteSAC: SAC with the route policy's defaults).

Command-line flags (--sac.gamma, ...) override what the recipe says.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ..config import build
from ..controllers.settings import MapConfig, Search
from ..errors import ConfigError
from ..swimmer.reward import RewardConstants
from .settings import Augmentation, DistilConfig, DynaConfig, Rewards, RouteSAC, SACConfig

SECTIONS = {"policy": {"augmentation": Augmentation, "reward": RewardConstants, "sac": SACConfig},
            "map": {"map": MapConfig, "search": Search},
            "route": {"distil": DistilConfig, "dyna": DynaConfig, "rewards": Rewards, "sac": RouteSAC}}
NAVIGATE_FAMILIES = ["single_obstacle", "obstacle_field", "passage", "along_wall", "open_water", "cave_navigate"]


@dataclass
class Recipe:
    kind: str
    datasets: list[Path]
    state: str | None = None
    sensor: str = "pressure_skin"
    seed: int = 0
    sections: dict = field(default_factory=dict)
    source: str | None = None  # the file's text, for the card
    map: Path | None = None  # route: the period map
    suite: Path | None = None  # route: the suite of the courses
    families: list[str] = field(default_factory=list)  # route: the suite's families the courses come from

    def card(self) -> dict:
        extra = {"map": None if self.map is None else self.map.name, "suite": self.suite.name,
                 "families": self.families} if self.kind == "route" else {}
        return {"kind": self.kind, "datasets": [p.name for p in self.datasets], "state": self.state,
                "sensor": self.sensor, "seed": self.seed, **extra,
                **{k: v.model_dump() for k, v in self.sections.items()}, "file": self.source}


def make(kind: str, datasets: list[Path], values: dict, state: str | None = None, sensor: str = "pressure_skin",
         seed: int = 0, source: str | None = None, map: Path | None = None, suite: Path | None = None,
         families: list[str] | None = None) -> Recipe:
    """A recipe from its parts; `values` maps each section to the settings it changes."""
    if kind == "route":
        if suite is None:
            raise ConfigError("suite: a route policy's courses come from a suite file (--suite)")
        state, families = "route", list(families or NAVIGATE_FAMILIES)
    if kind == "policy":
        from ..swimmer.sensors import SENSORS  # here, not at the top: the command line's parser reads SECTIONS
        from ..swimmer.state import STATE_KINDS

        if state not in STATE_KINDS:
            raise ConfigError(f"state: must be one of {', '.join(STATE_KINDS)}, got {state!r}")
        if sensor not in SENSORS:
            raise ConfigError(f"sensor: must be one of {', '.join(SENSORS)}, got {sensor!r}")
    if not datasets:
        raise ConfigError("datasets: name at least one dataset file")
    sections = {}
    for name, cls in SECTIONS[kind].items():
        settings = dict(values.get(name) or {})
        if "seed" in cls.model_fields and "seed" not in settings:
            settings["seed"] = seed  # one seed for the whole recipe, unless a section sets its own
        sections[name] = build(cls, settings, name)
    return Recipe(kind, [Path(p) for p in datasets], state, sensor, seed, sections, source,
                  None if map is None else Path(map), None if suite is None else Path(suite), list(families or []))


def kind_of(path: str | Path) -> str | None:
    """The `kind:` a recipe file declares."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError):
        raise ConfigError(f"{path}: cannot read it as YAML") from None
    return data.get("kind") if isinstance(data, dict) else None


def load(path: str | Path, kind: str) -> Recipe:
    """The recipe in `path`; a bad file is one ConfigError naming the file and the field."""
    path = Path(path)
    try:
        text = path.read_text()
        data = yaml.safe_load(text)
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must be a mapping of recipe fields")
    if data.get("kind") != kind:
        raise ConfigError(f"{path}: kind: this command takes a {kind} recipe, got {data.get('kind')!r}")
    known = {"datasets", "seed", *SECTIONS[kind], *(("state", "sensor") if kind == "policy" else ()),
             *(("map", "suite", "families") if kind == "route" else ())}
    unknown = sorted(set(data) - known - {"kind"})
    if unknown:
        raise ConfigError(f"{path}: {unknown[0]}: unknown key (known: {', '.join(sorted(known))})")
    datasets = data.get("datasets") or []
    if not isinstance(datasets, list) or not all(isinstance(d, str) for d in datasets):
        raise ConfigError(f"{path}: datasets: must be a list of file paths")
    files = {k: (path.parent / data[k]).resolve() for k in ("map", "suite") if isinstance(data.get(k), str)}
    try:
        return make(kind, [(path.parent / d).resolve() for d in datasets], {k: data.get(k) for k in SECTIONS[kind]},
                    data.get("state"), data.get("sensor", "pressure_skin"), int(data.get("seed", 0)), text,
                    files.get("map"), files.get("suite"), data.get("families"))
    except ConfigError as e:
        raise ConfigError(f"{path}: {e}") from None


def override(recipe: Recipe, values: dict[str, dict], datasets: list[Path] | None = None, state: str | None = None,
             sensor: str | None = None, seed: int | None = None) -> Recipe:
    """The recipe with command-line values on top."""
    seed = recipe.seed if seed is None else seed
    merged = {}
    for name, cls in SECTIONS[recipe.kind].items():
        current = recipe.sections[name].model_dump()
        if "seed" in current and seed != recipe.seed and "seed" not in values.get(name, {}):
            current["seed"] = seed
        merged[name] = {**current, **values.get(name, {})}
    return make(recipe.kind, datasets or recipe.datasets, merged, state or recipe.state, sensor or recipe.sensor, seed,
                recipe.source, recipe.map, recipe.suite, recipe.families)
