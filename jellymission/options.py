"""Each command's own options, one model per command; cli.py generates the command's flags, their help and
their defaults from it (config.add_options), and reads them back into it (config.options). The settings
of what a command makes (--sac.gamma and the like) are the recipe sections' models, not these.

A field's flag is its name (`--first-seed` for first_seed); a bool that defaults to True is `--no-NAME`.
Light on purpose: the parser is built from these without loading the solver or torch."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator

from .config import Settings

Stepping = Literal["reference", "fast"]  # swimmer.stepping.PRESETS
Coupling = Literal["explicit", "implicit"]
POSITIONAL = {"positional": True}


def _progress() -> bool:
    return Field(True, description="no progress bar on stderr")


class BenchOptions(Settings):
    grid: list[int] = Field([512], description="grid points per side, or NX NY for a rectangle (each 2^a 3^b 5^c 7^d)",
                            min_length=1, max_length=2, json_schema_extra={"metavar": "N"})
    threads: int = Field(1, description="FFTW threads", ge=1)
    steps: int = Field(60, description="timed steps (the median is reported)", ge=1)
    decision: bool = Field(False, description="time one decision (T/4) of the bell with sensors and rigid markers "
                           "instead of a step")
    box: float = Field(1.6, description="with --decision: 1.6 (a wall, 256^2) or 3.2 (a cave, 512^2)", gt=0)
    stepping: Stepping = Field("fast", description="with --decision: the stepping preset")
    decisions: int = Field(6, description="with --decision: timed decisions (the median is reported)", ge=1)
    mission: Path | None = Field(None, description="with --decision: time a decision in this mission's scene (its "
                                 "box, grid and markers)")
    against_box: float | list[float] | None = Field(None, description="with --mission: also time the mission in "
                                                    "this solver.box (3.2, or LX,LY) in the same process",
                                                    json_schema_extra={"metavar": "BOX"})
    as_json: bool = Field(False, description="print one JSON object", json_schema_extra={"flag": "--json"})

    @field_validator("against_box", mode="before")
    @classmethod
    def _sides(cls, value):
        if isinstance(value, str):
            sides = value.split(",")
            return sides[0] if len(sides) == 1 else sides
        return value


class SwimOptions(Settings):
    action: str = Field("A0", description="A0 forward, A1 right, A2 left, A3 drift")
    periods: float = Field(10.0, description="periods to swim", gt=0)
    resolution: int = Field(16, description="grid cells per bell diameter (16 or 32)", ge=1)
    re: float = Field(100.0, description="Reynolds number f d0^2 / nu", gt=0)
    regulation: bool = Field(True, description="apply the action in every quarter")
    self_propelled: bool = Field(False, description="take the muscle loads' net force and torque back over the bell "
                                 "(the paper's loads tow it)")
    stepping: Stepping = Field("reference", description="a (coupling, dt) preset per resolution")
    coupling: Coupling | None = Field(None, description="the fluid-structure coupling (default: the preset's)")
    dt: float | None = Field(None, description="time step (default: the preset's)", gt=0)
    progress: bool = _progress()
    as_json: bool = Field(False, description="print one JSON object", json_schema_extra={"flag": "--json"})


class WallStudyOptions(Settings):
    re: list[float] = Field([10.0, 100.0, 1000.0], description="Reynolds numbers")
    dw: list[float] = Field([1.0, 1.5, 2.0, 2.5, 3.0], description="wall distances in d0")
    periods: float = Field(10.0, description="periods each case swims", gt=0)
    resolution: int = Field(16, description="grid cells per bell diameter", ge=1)
    stepping: Stepping = Field("reference", description="a (coupling, dt) preset per resolution")
    coupling: Coupling | None = Field(None, description="the fluid-structure coupling (default: the preset's)")
    dt: float | None = Field(None, description="time step (default: the preset's)", gt=0)
    out: Path = Field(Path("out/wall-study"), description="output folder; a second run keeps its finished cases")
    workers: int | None = Field(None, description="local processes (default: one per core)", ge=1)
    cluster: str | None = Field(None, description="address of a Dask scheduler to run the cases on")
    progress: bool = _progress()


class WakeStudyOptions(Settings):
    spacings: list[float] = Field([1.5, 2.0, 3.0, 4.0], description="centre distances between the two bells, in d0")
    layouts: list[Literal["in_line", "side_by_side"]] = Field(
        ["in_line", "side_by_side"], description="in_line: the follower right behind the leader; side_by_side: "
        "level, apart across")
    periods: int = Field(10, description="periods each case swims from rest (A0 throughout); the late speed is "
                         "taken over the last half", ge=1)
    resolution: int = Field(16, description="grid cells per bell diameter", ge=1)
    box: float = Field(1.6, description="side of the periodic fluid box (0.1 = 1 d0)", gt=0)
    stepping: Stepping = Field("fast", description="a (coupling, dt) preset per resolution")
    out: Path = Field(Path("out/wake-study"), description="output folder; a second run keeps its finished cases")
    workers: int | None = Field(None, description="local processes (default: one per core)", ge=1)
    cluster: str | None = Field(None, description="address of a Dask scheduler to run the cases on")
    progress: bool = _progress()


class CollectOptions(Settings):
    campaign: Path = Field(description="campaign YAML file (missions/campaigns/)", json_schema_extra=POSITIONAL)
    out: Path = Field(description="dataset file (.h5); finished episodes go to OUT.parts/")
    workers: int | None = Field(None, description="local processes (default: one per core)", ge=1,
                                json_schema_extra={"group": "where"})
    cluster: str | None = Field(None, description="address of a Dask scheduler to run the episodes on",
                                json_schema_extra={"group": "where"})
    resume: bool = Field(False, description="continue (or grow) a campaign already on disk: finished "
                         "episodes are kept, the rest run; without it an OUT that exists is refused")
    progress: bool = _progress()


class FitMapOptions(Settings):
    dataset: list[Path] = Field([], description="dataset files (their episodes together); default: the recipe's",
                                json_schema_extra={"positional": "*"})
    recipe: Path | None = Field(None, description="a recipe file (missions/recipes/*.yaml)")
    out: Path = Field(description="map file (.pt, a controller for evaluate and missions); its card goes beside it")
    seed: int | None = Field(None, description="seed of every section that has one (default 0)", ge=0)
    progress: bool = _progress()


class TrainOptions(FitMapOptions):
    out: Path = Field(description="policy file (.pt); curves and card go beside it")
    state: Literal["force15", "baseline12", "route"] | None = Field(
        None, description="the policy's state; route: trained in the period map's world (--map, --suite)")
    map: Path | None = Field(None, description="route: the period map file (default the shipped mpc's)")
    suite: Path | None = Field(None, description="route: the suite whose families give the courses")
    families: list[str] | None = Field(None, description="route: the suite's families (default all navigate ones)")
    sensor: Literal["lagrangian", "pressure_skin"] | None = Field(
        None, description="the force sensor a force15 state reads (default pressure_skin)")


class FinetuneOptions(Settings):
    policy: Path = Field(description="the route policy file (.pt), e.g. jellymission/controllers/shipped/route.pt",
                         json_schema_extra=POSITIONAL)
    suite: Path = Field(description="the suite whose navigate families give the missions")
    families: list[str] | None = Field(None, description="the suite's families (default the policy's)")
    decisions: int | None = Field(None, description="real solver decisions to collect (finetune.decisions)", ge=1)
    out: Path = Field(description="the fine-tuned policy file (.pt)")
    workers: int | None = Field(None, description="worker processes (default finetune.episodes)", ge=1)
    cluster: str | None = Field(None, description="a Dask scheduler address instead of local workers")
    resume: bool = Field(False, description="go on from OUT.fluid.h5 and OUT.state.pt")
    campaigns: Path = Field(Path("missions") / "campaigns", description="where the campaigns the policy was trained "
                            "on are, where its card's paths do not hold them (relative to the current folder)")
    progress: bool = _progress()


class RunOptions(Settings):
    mission: Path = Field(description="the mission YAML file", json_schema_extra=POSITIONAL)
    out: Path | None = Field(None, description="output folder (default: out/<mission name>)")
    seed: int | None = Field(None, description="replace the mission's seed")
    progress: bool = _progress()
    resume: bool = Field(False, description="continue the run checkpointed in --out")
    force: bool = Field(False, description="replace the run (finished or not) in --out; without it a folder "
                        "holding a run is refused")


class ValidateOptions(Settings):
    mission: Path = Field(description="the mission YAML file", json_schema_extra=POSITIONAL)


class SuiteOptions(Settings):
    action: Literal["show"] = Field(description="show: list the families, or print one instance's mission",
                                    json_schema_extra=POSITIONAL)
    suite: Path = Field(description="the suite YAML file (missions/suites/)", json_schema_extra=POSITIONAL)
    family: str | None = Field(None, description="the family (without it: list the families and their seeds)")
    split: Literal["tuning", "held-out", "held_out", "test"] = Field("test", description="which seed range")
    index: int = Field(0, description="instance index within the split (its seed: first + index)", ge=0)
    check: bool = Field(False, description="also build the instance's world, as run would")


class ShipOptions(Settings):
    items: list[str] = Field(description="evaluation folders (jellymission evaluate --out) and the controllers to "
                             "ship", json_schema_extra={"positional": True, "metavar": "DIR | NAME=POLICY.pt"})
    note: str | None = Field(None, description="a note for the card: how the controller was chosen")
    into: Path | None = Field(None, description="the folder to ship into (default the package's controllers/shipped)")
