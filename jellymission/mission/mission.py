"""The library face of a mission: `Mission.from_yaml(path).run(out=...)`, or a mission built in Python
around your own cave polygon. The command line (`jellymission run | validate | schema`) calls this."""

from __future__ import annotations

import sys
from functools import cached_property
from pathlib import Path

import numpy as np
import yaml
from pydantic import ValidationError

from .. import controllers
from ..errors import ConfigError, GeometryError, MissionError
from . import scene as scenes
from .document import read_document
from .schema import MissionSpec, error_lines


class Mission:
    def __init__(self, spec: MissionSpec, base_dir: str | Path = ".", cave=None):
        self.spec = spec
        self.base_dir = Path(base_dir).resolve()
        self.cave_shape = cave

    @classmethod
    def from_yaml(cls, path: str | Path) -> Mission:
        path = Path(path)
        try:
            document = read_document(path)
        except ConfigError as e:
            raise MissionError([str(e)]) from None
        return cls.from_dict(document, base_dir=path.resolve().parent)

    @classmethod
    def from_dict(cls, document: dict, base_dir: str | Path = ".", cave=None) -> Mission:
        """A mission from the same keys as a file; `cave` may be a Shapely polygon or a list of (x, y)
        points instead of a world.cave file. Paths resolve relative to `base_dir`."""
        try:
            spec = MissionSpec.model_validate(document)
        except ValidationError as e:
            raise MissionError(error_lines(e)) from None
        return cls(spec, base_dir, cave)

    def with_seed(self, seed: int) -> Mission:
        if not (isinstance(seed, int) and 0 <= seed <= 2**32 - 1):
            raise MissionError([f"--seed: must be an integer in [0, 2^32), got {seed!r}"])
        return Mission(self.spec.model_copy(update={"seed": seed}), self.base_dir, self.cave_shape)

    @cached_property
    def scene(self) -> scenes.Scene:
        try:
            return scenes.build(self.spec, self.base_dir, self.cave_shape)
        except MissionError:
            raise
        except (ConfigError, GeometryError) as e:
            raise MissionError([str(e)]) from None

    @cached_property
    def controller(self):
        """The first bell's controller (a team of one's only one)."""
        return self.controllers[0]

    @cached_property
    def controllers(self) -> list:
        """One controller a bell, each with its own state: a team's bells may fly different policies."""
        spec, loaded = self.spec, []
        for k, bell in enumerate(spec.bells):
            try:
                loaded.append(controllers.load(spec.policy_of(k), self.base_dir, bell.sensor))
            except ConfigError as e:
                where = f"swimmers.{k}.policy" if spec.swimmers is not None and bell.policy else "policy"
                message = str(e)
                raise MissionError([message if message.startswith(("policy", "swimmers")) else f"{where}: {message}"]) from None
        return loaded

    def validate(self) -> Mission:
        """Everything a run checks before it writes anything: schema, files, geometry, box, policy. A shipped
        controller is checked by its name and card, its network loaded when the run builds it; a .pt file is
        loaded here (only its contents say whether it is a policy)."""
        self.scene  # noqa: B018
        try:
            fits = all(controllers.shipped_fits(self.spec.policy_of(k), bell.sensor)
                       for k, bell in enumerate(self.spec.bells))
        except ConfigError as e:
            raise MissionError([str(e)]) from None
        if not fits:
            self.controllers  # noqa: B018
        return self

    def resolved(self, cave_file: Path | None = None) -> str:
        """The mission with every default filled in and paths made absolute: what the run ran."""
        scene = self.scene
        data = self.spec.model_dump(mode="json")
        if scene.cave_path is not None:
            data["world"]["cave"] = str(scene.cave_path)
        elif cave_file is not None:
            data["world"]["cave"] = str(cave_file)
        data["world"]["domain"] = list(scene.world.domain)
        if self.spec.swimmers is None:  # a team of one: its file reads as it always has
            data.pop("swimmers")
            data["swimmer"]["start"] = [float(v) for v in scene.start]
            if data["team"] == type(self.spec.team)().model_dump(mode="json"):
                data.pop("team")
            if scene.target is not None:
                data["target"] = [float(v) for v in scene.target]
        else:  # a team: every bell's start and target as resolved
            data.pop("swimmer")
            for bell, start, target in zip(data["swimmers"], scene.starts, scene.targets):
                bell["start"] = [float(v) for v in start]
                bell["target"] = None if target is None else [float(v) for v in target]
        if scene.flow is not None:
            box = scene.flow.box
            data["solver"]["box"] = box if np.isscalar(box) else [float(v) for v in box]
        header = (f"# {self.spec.name}: the mission as run, every default filled in and paths made absolute\n"
                  "# (jellymission run on this file repeats the run).\n")
        return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)

    def run(self, out: str | Path | None = None, *, resume: bool = False, force: bool = False,
            progress: bool = False) -> dict:
        """Run the mission into `out` (default out/<name>); returns the summary (also in out/summary.json).
        A folder holding a finished run is refused unless `force` (replace it); `resume` continues the
        run checkpointed there."""
        from ..files import write_text
        from ..rundir import check_out
        from .run import MissionRun, refuse_finished

        self.validate()
        out = check_out(Path(out) if out is not None else Path("out") / self.spec.name)
        refuse_finished(out, resume, force)
        if progress:  # torch, the solver and the plans take seconds to load: say at once that the run has begun
            print(f"{self.spec.name}: {'resuming' if resume else 'starting'} in {out} ({self.spec.dynamics}, "
                  f"policy {self.spec.policy}): loading the controller and the fluid", file=sys.stderr, flush=True)
        cave_file = None
        if self.cave_shape is not None:
            # a cave given as a shape is kept beside the outputs, so the resolved mission can be rerun
            out.mkdir(parents=True, exist_ok=True)
            cave_file = write_text(out / "cave.wkt", self.scene.world.cave.wkt + "\n").resolve()
        return MissionRun(self.scene, self.controllers, out, self.resolved(cave_file), progress).execute(resume, force)

    def swim(self, checkpoints: str | Path | None = None, controller=None):
        """Run the mission in memory, writing nothing: (summary, the MissionRun with its episode and log).
        With `checkpoints`, a folder: checkpointed there, continued from there when a stopped swim of the
        same mission left one, and the folder removed at the end (MissionRun.swim). With `controller`, that
        controller swims instead of the one the mission's policy names."""
        from .run import MissionRun

        if controller is None:
            self.validate()
            controller = self.controllers
        else:
            self.scene  # noqa: B018  (the world, the start and the box, checked before anything swims)
        run = MissionRun(self.scene, controller, checkpoints, self.resolved(), progress=False)
        return run.swim(kept=checkpoints is not None), run
