"""The suite file (missions/suites/*.yaml): families of seeded missions, each a mission template plus a
generator's jitter, with seed ranges for tuning, held-out and test, each within its range of
jellymission/seeds.py, so that no two share a seed. Validated like a mission
file: unknown keys and wrong types are one line naming the field (exit 2 from the command line).

    name: navigation
    defaults: {solver: {resolution: 16, stepping: fast}, limits: {periods: 60}}   # mission keys, every family
    splits: {tuning: {first: 10000, count: 4}, held_out: {first: 2000, count: 10}, test: {first: 1000, count: 10}}
    families:
      single_obstacle:
        generator: single_obstacle          # one of families.GENERATORS
        template: {limits: {periods: 50}}   # mission keys over the defaults
        jitter: {}                          # the generator's parameters (families.py)
        splits: {test: {first: 1000, count: 20}}   # over the suite's splits

Instance i of a split is the seed first + i; its mission is defaults, then template, then what the
generator draws from the seed (start, heading, target, world, box), merged key by key (lists replace).
"""

from __future__ import annotations

import copy
from functools import cached_property
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, model_validator

from .. import seeds
from ..errors import ConfigError, did_you_mean
from ..mission.document import read_document
from ..mission.mission import Mission, MissionError
from ..mission.schema import FiniteFloat, Int, MissionSpec, Section, error_lines
from .families import GENERATORS

SPLITS = ("tuning", "held_out", "test")


class SeedRange(Section):
    first: Int = Field(ge=0, le=2**32 - 10_001, description="the seed of instance 0")
    count: Int = Field(ge=1, le=10_000, description="how many instances, seeds first .. first + count - 1")

    @property
    def seeds(self) -> range:
        return range(self.first, self.first + self.count)


class Splits(Section):
    tuning: SeedRange | None = Field(None, description="seeds to tune controllers on")
    held_out: SeedRange | None = Field(None, description="seeds to choose between tuned variants on")
    test: SeedRange | None = Field(None, description="seeds to report on, met only once")


class Family(Section):
    generator: Literal[tuple(GENERATORS)] = Field(description="what varies from seed to seed")  # type: ignore[valid-type]
    template: dict[str, Any] = Field({}, description="mission keys over the suite's defaults")
    jitter: dict[str, Any] = Field({}, description="the generator's parameters (jellymission/suites/families.py)")
    scale: Annotated[FiniteFloat, Field(gt=0, le=10)] = Field(
        1.0, description="every generated length times this (a smaller box for tests); the cave families: 1 only")
    splits: Splits = Field(Splits(), description="seed ranges over the suite's")
    description: str = Field("", description="what the family tests")


class SuiteSpec(Section):
    name: Annotated[str, Field(strict=True, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")] = Field(
        description="suite name")
    description: str = Field("", description="what the suite is for")
    defaults: dict[str, Any] = Field({}, description="mission keys for every family")
    splits: Splits = Field(Splits(), description="seed ranges of every family that gives none")
    families: dict[Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_-]{0,40}$")], Family] = Field(
        min_length=1, description="the families, by name")

    @model_validator(mode="after")
    def _splits(self):
        for name, family in self.families.items():
            ranges = {split: getattr(family.splits, split) or getattr(self.splits, split) for split in SPLITS}
            missing = [split for split, r in ranges.items() if r is None]
            if missing:
                raise ValueError(f"families.{name}.splits: no seed range for {', '.join(missing)} "
                                 "(give it here or in the suite's splits)")
            for split, r in ranges.items():  # each split in its own range (jellymission/seeds.py): never shared
                problem = seeds.outside(split, r.first, r.count)
                if problem:
                    raise ValueError(f"families.{name}.splits: {problem}")
            if family.scale != 1.0 and not GENERATORS[family.generator][2]:
                raise ValueError(f"families.{name}.scale: the {family.generator} generator does not scale")
        return self


def merge(base: dict, over: dict) -> dict:
    """`over` on `base`, mapping by mapping; anything else in `over` replaces."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _clean(value):
    """Plain YAML/JSON values: tuples as lists, numpy scalars as Python numbers."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return value.item()
    return value


class Suite:
    """A validated suite file: its families, and the mission dict of every instance."""

    def __init__(self, spec: SuiteSpec, base_dir: str | Path = ".", path: Path | None = None):
        self.spec = spec
        self.base_dir = Path(base_dir).resolve()
        self.path = path
        self.params = {}
        lines = []
        for name, family in spec.families.items():
            model = GENERATORS[family.generator][0]
            try:
                self.params[name] = model.model_validate(family.jitter)
            except ValidationError as e:
                lines += [f"families.{name}.jitter.{line}" for line in error_lines(e, model)]
        if lines:
            raise MissionError(lines)
        for name in spec.families:  # a template that cannot make a mission is refused here, not half way
            document = self.instance(name, "test", 0)
            try:
                MissionSpec.model_validate(document)
            except ValidationError as e:
                raise MissionError([f"families.{name}.template.{line}" for line in error_lines(e)]) from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> Suite:
        path = Path(path)
        try:
            document = read_document(path)
        except ConfigError as e:  # the document reader's one line names the file
            raise MissionError([str(e).replace("a mission", "a suite").replace("mission file", "suite file")]) from None
        return cls.from_dict(document, path.resolve().parent, path)

    @classmethod
    def from_dict(cls, document: dict, base_dir: str | Path = ".", path: Path | None = None) -> Suite:
        try:
            spec = SuiteSpec.model_validate(document)
        except ValidationError as e:
            # a check across fields names its own field first; the rest have their path
            raise MissionError([line.removeprefix("mission: ") if line.startswith("mission: families.")
                                else line.replace("mission:", "suite:", 1) for line in error_lines(e, SuiteSpec)]) from None
        return cls(spec, base_dir, path)

    @property
    def families(self) -> list[str]:
        return list(self.spec.families)

    def _check_family(self, family: str, flag: str) -> None:
        if family not in self.spec.families:
            raise MissionError([f"{flag}: no family {family!r} in the suite{did_you_mean(family, self.families)} "
                                f"(it has {', '.join(self.families)})"])

    def seeds(self, family: str, split: str) -> range:
        split = split.replace("-", "_")
        if split not in SPLITS:
            raise MissionError([f"--split: {split!r} is not one of tuning, held-out, test"])
        self._check_family(family, "--families")
        f = self.spec.families[family]
        return (getattr(f.splits, split) or getattr(self.spec.splits, split)).seeds

    def instance(self, family: str, split: str, index: int) -> dict:
        """The mission dict of instance `index` of the split: an ordinary mission (jellymission run runs it)."""
        self._check_family(family, "--family")
        seeds = self.seeds(family, split)
        if not 0 <= index < len(seeds):
            raise MissionError([f"--index: {index} is outside 0-{len(seeds) - 1} ({family}, {split})"])
        return self.mission(family, seeds[index])

    def mission(self, family: str, seed: int, relative: bool = False) -> dict:
        """The mission of `seed`. A cave file is made absolute so that the mission runs anywhere, or with
        `relative` kept as the suite file names it (relative to base_dir): what an evaluation's records
        hold, so that they stay valid in another checkout."""
        f = self.spec.families[family]
        _, generate, _ = GENERATORS[f.generator]
        drawn = generate(seed, self.params[family], f.scale, self.base_dir)
        document = merge(merge(self.spec.defaults, f.template), drawn)
        if "swimmers" in document:  # a team: what the defaults and template say of the one swimmer, each bell's
            one = document.pop("swimmer", {})
            document["swimmers"] = [{**one, **bell} for bell in document["swimmers"]]
        document.pop("name", None)
        first = {"name": f"{family}-{seed}", "kind": document.pop("kind", "navigate"), "seed": seed}
        document = {**first, **{k: v for k, v in document.items() if k != "seed"}}
        cave = document.get("world", {}).get("cave")
        if isinstance(cave, str) and not relative:
            document["world"]["cave"] = str((self.base_dir / cave).resolve())
        return _clean(document)

    def build(self, document: dict) -> Mission:
        return Mission.from_dict(document, base_dir=self.base_dir)

    @cached_property
    def text(self) -> str:
        return self.path.read_text() if self.path is not None else ""


def load_suite(path: str | Path) -> Suite:
    return Suite.from_yaml(path)
