"""The settings of `jellymission evaluate`, declared once: the command's flags, their defaults and help are
read from this model, and the evaluator takes it whole. Light on purpose (pydantic only): the command line
builds its parser from it on every call."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field

if TYPE_CHECKING:
    from .schema import Suite

NAVIGATION = Path("missions") / "suites" / "navigation.yaml"  # relative to the current folder: a clone's root
SINGLE_OBSTACLE = "single_obstacle"


class Evaluation(BaseModel):
    """What `jellymission evaluate` runs and how: its one declaration of settings (the flags are made from it)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    suite: Path | None = Field(None, description="the suite file whose families are run (default "
                               "missions/suites/navigation.yaml, its single_obstacle family only)")
    split: Literal["tuning", "held_out", "test"] = Field("test", description="which seed range of each family")
    families: list[str] | None = Field(None, description="these families of the suite (default: every family of "
                                       "--suite; without --suite, single_obstacle)")
    first_seed: int | None = Field(None, ge=0, description="the seed of each family's first instance (default: "
                                   "the split's first)")
    count: int | None = Field(None, ge=1, description="instances of each family, seeds first_seed on (default: "
                              "the split's count; --layouts is the same setting)")
    periods: float | None = Field(None, gt=0, description="period limit of every run (default: each family's)")
    resolution: int | None = Field(None, ge=4, description="grid cells per d0 of every run (default: the suite's)")
    baseline: str = Field("heading", description="the controller whose runs the paired differences are against")
    workers: int = Field(1, ge=1, description="local worker processes")
    cluster: str | None = Field(None, description="address of a Dask scheduler, instead of local workers")

    def suite_path(self) -> Path:
        return self.suite if self.suite is not None else NAVIGATION

    def chosen(self, suite: Suite) -> list[str]:
        if self.families:
            return list(self.families)
        return suite.families if self.suite is not None else [SINGLE_OBSTACLE]

    def seeds(self, suite: Suite, family: str) -> range:
        """The family's seeds: the split's range, or the part of it (or another) that first_seed and count pick."""
        split = suite.seeds(family, self.split)  # an unknown family is refused here, before any run
        first = split.start if self.first_seed is None else self.first_seed
        return range(first, first + (len(split) if self.count is None else self.count))

    def mission(self, suite: Suite, family: str, seed: int) -> dict:
        """The instance's mission as its records keep it (a cave file relative to the suite), with this
        evaluation's period limit and resolution where it gives them."""
        document = json.loads(json.dumps(suite.mission(family, seed, relative=True)))  # plain JSON, as records hold it
        if self.periods is not None:
            document["limits"] = {**document.get("limits", {}), "periods": float(self.periods)}
        if self.resolution is not None:
            document["solver"] = {**document.get("solver", {}), "resolution": self.resolution}
        return document
