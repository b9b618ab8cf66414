"""The settings of `jellymission evaluate`, declared once: `Evaluation` is what the evaluator takes whole,
`EvaluateOptions` adds what the command runs and where; the command's flags, their defaults and help are
generated from it (config.add_options). Light on purpose (pydantic only): the command line builds its
parser from it on every call."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from pydantic import Field, field_validator

from ..config import Settings

if TYPE_CHECKING:
    from .schema import Suite

NAVIGATION = Path("missions") / "suites" / "navigation.yaml"  # relative to the current folder: a clone's root
SINGLE_OBSTACLE = "single_obstacle"
SPLITS = ("tuning", "held_out", "test")  # as suites.schema names them; held-out is the same split
WHERE = {"group": "where"}  # local workers or a cluster, not both


class Evaluation(Settings):
    """What an evaluation runs and how: its one declaration of settings."""

    suite: Path | None = Field(None, description="the suite file whose families are run (default "
                               "missions/suites/navigation.yaml, its single_obstacle family only)")
    split: str = Field("test", description="which seed range of each family: tuning, held-out or test")
    families: list[str] | None = Field(None, description="these families of the suite (default: every family of "
                                       "--suite; without --suite, single_obstacle)")
    first_seed: int | None = Field(None, ge=0, description="the seed of each family's first instance (default: "
                                   "the split's first)")
    count: int | None = Field(None, ge=1, description="instances of each family, seeds first-seed on (default: "
                              "the split's count)", json_schema_extra={"flag": "--layouts"})
    runs: int = Field(1, ge=1, description="runs of every instance and controller: the first as the suite draws "
                      "it, the others from starts moved up to 0.05 d0 and turned up to 2 degrees; each instance "
                      "then counts by the median of its runs")
    periods: float | None = Field(None, gt=0, description="period limit of every run (default: each family's)")
    resolution: int | None = Field(None, ge=4, description="grid cells per d0 of every run (default: the suite's)")
    baseline: str = Field("heading", description="the controller whose runs the paired differences are against")
    workers: int = Field(1, ge=1, description="local worker processes", json_schema_extra=WHERE)
    cluster: str | None = Field(None, description="address of a Dask scheduler, instead of local workers",
                                json_schema_extra=WHERE)

    @field_validator("split", mode="before")
    @classmethod
    def _split(cls, value):
        named = value.replace("-", "_") if isinstance(value, str) else value
        if named not in SPLITS:
            raise ValueError(f"{value!r} is not one of tuning, held-out, test")
        return named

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


class EvaluateOptions(Evaluation):
    """`jellymission evaluate`: the evaluation's settings, the controllers it runs and where it writes."""

    policies: list[str] = Field(description="policy files (.pt), shipped names (mpc, route, force15, ...) or heading",
                                min_length=1, json_schema_extra={"positional": "+"})
    out: Path = Field(Path("out/evaluation"), description="runs go to OUT/runs/, summary and figures to OUT/; the "
                     "same command again keeps the finished runs there and runs only the missing ones, so an "
                     "interrupted evaluation continues; another OUT starts afresh")
    progress: bool = Field(True, description="no progress bar on stderr")

    def evaluation(self) -> Evaluation:
        return Evaluation(**{name: getattr(self, name) for name in Evaluation.model_fields})
