"""A mission run: the episode loop (jellymission.episode) on the mission's scene, with checkpoints every
few periods, so that a killed run resumed with --resume ends exactly as an unbroken one would.

A run's folder holds, while it runs, `.checkpoint/` (the last two checkpoint generations and the
vorticity frames for the recording), `.lock` (one run at a time) and `mission.resolved.yaml`; the
other outputs are written at the end. A folder holding a finished run (its summary.json) or an
unfinished one (a checkpoint) is refused unless the run is told to resume it or, with `force`, to
replace it.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from ..bodies import FluidBody, KinematicBody
from ..episode import Episode, Watch
from ..errors import ConfigError
from ..files import write_csv, write_json, write_npy, write_text
from ..planning.team import Team
from ..rundir import Checkpoints, check_out, hold
from ..scales import PERIOD, QUARTER
from ..swimmer.state import COL
from ..swimmer.swimmer import Swimmer
from . import outputs
from .scene import Scene
from .summary import coverage_text

CHECKPOINT = ".checkpoint"
OUTPUTS = ("summary.json", "trajectory.csv", "recording.rrd", "map.png")
# what a run's folder holds (docs/outputs-reference.md)
FILES = {
    "summary.json": "the run's result and provenance (written last: a folder with it holds a finished run)",
    "trajectory.csv": "one row per state, the columns below",
    "recording.rrd": "the rerun recording (output.record): open it with `rerun recording.rrd`",
    "map.png": "the final map (output.map): boundary, what was seen, track, start and target",
    "mission.resolved.yaml": "the mission as run, every default filled in and paths made absolute; `jellymission "
                             "run` on it repeats the run",
    "cave.wkt": "only for a cave given as a shape in Python: the cave, which the resolved mission names",
    ".checkpoint/": "while the run goes, its last two checkpoints and the vorticity frames; removed at the end",
    ".lock": "the lock that keeps a second run out while one runs; empty when nobody holds it, and kept (deleting it "
             "could let two runs in at once)",
}


class RunError(ConfigError):
    """A run that cannot start in this output folder (exit code 2, like bad input)."""


def refuse_finished(out: Path, resume: bool, force: bool) -> None:
    """Before anything is written: a finished run in `out` is replaced only with `force`."""
    if resume and force:
        raise RunError("--resume, --force: give one (--resume continues a checkpointed run, --force replaces it)")
    summary = Path(out) / "summary.json"
    if force or resume or not summary.is_file():
        return
    try:
        done = json.loads(summary.read_text())
        what = f"mission '{done['mission']}', {done['status']} at {done['t_over_T']:g} T"
    except (OSError, ValueError, KeyError, TypeError):
        what = "its summary.json"
    raise RunError(f"--out {out}: holds a finished run ({what}); pass --force to replace it, or give another --out")


def mission_hash(resolved: str) -> str:
    """What a checkpoint must match to be resumed: the resolved mission less its period limit, which
    only says when to stop, so that a run may be resumed with a later limit."""
    data = yaml.safe_load(resolved)
    data.get("limits", {}).pop("periods", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode("utf-8")).hexdigest()


def make_body(scene: Scene):
    """Every bell of the mission in one body: one fluid, or the kinematic preview."""
    team = len(scene.starts) > 1
    if scene.flow is None:
        return KinematicBody(scene.world, scene.starts if team else scene.start, scene.headings if team else scene.heading)
    from solvers import RigidBoundary

    rigids = [RigidBoundary("world", scene.markers)] if len(scene.markers) else []
    solver = scene.spec.solver
    # a worker of a pool shares the cores with its siblings: FFTW threads would wait for each other
    threads = solver.threads if multiprocessing.parent_process() is None else 1
    starts = scene.starts - scene.origin
    swimmer = Swimmer(starts if team else starts[0], scene.headings if team else scene.heading, scene.flow,
                      rigids=rigids, threads=threads, fft_plan=solver.fft_plan)
    return FluidBody(swimmer, scene.origin)


def load_body(scene: Scene, path: Path):
    if scene.flow is None:
        return KinematicBody.load(path, scene.world, scene.starts, scene.headings)
    return FluidBody.load(path, scene.origin)


class MissionRun:
    def __init__(self, scene: Scene, controller, out: Path | None, resolved: str, progress: bool = True):
        """`controller`: one Controller (a team of one's), or one a bell."""
        self.scene = scene
        self.spec = scene.spec
        self.controllers = list(controller) if isinstance(controller, (list, tuple)) else [controller]
        self.out = Path(out) if out is not None else Path(".")  # swim() writes nothing there
        self.resolved = resolved
        self.hash = mission_hash(resolved)
        self.progress_enabled = progress
        self.fluid = self.spec.dynamics == "fluid"
        self.checkpoints = Checkpoints(self.out / CHECKPOINT)
        self.frames_dir = self.out / CHECKPOINT / "frames"
        self.checkpoint_decisions = max(1, int(round(self.spec.output.checkpoint_every * PERIOD / QUARTER)))
        self.episode: Episode | None = None

    @property
    def controller(self):
        """The first bell's controller (a team of one's only one)."""
        return self.controllers[0]

    def _episode(self, body) -> Episode:
        scene = self.scene
        team = Team(scene.world, list(scene.starts), list(scene.targets), scene.navigation, scene.team)
        # the gap to the boundaries is measured; unless limits.contact_ends, a mission swims on through
        # contact and ends (left_box) only where the bell reaches the kernel width of the fluid box's edge
        watch = (Watch(scene.markers + scene.origin, scene.flow, scene.origin, ends=self.spec.limits.contact_ends)
                 if self.fluid else None)
        return Episode(body, self.controllers, team, watch=watch,
                       periods=self.spec.limits.periods, finish=scene.team.finish)

    @property
    def log(self):
        return self.episode.log

    # --- the run ------------------------------------------------------------------------------
    def execute(self, resume: bool = False, force: bool = False) -> dict:
        check_out(self.out)
        refuse_finished(self.out, resume, force)
        with hold(self.out, f"jellymission run {self.spec.name}"):
            self.segment_start = time.perf_counter()
            self._prepare_folder(resume, force)
            self.saved_at = self._load() if resume else self._fresh()
            bar = self._bar()
            try:
                status = self.episode.run(before=self._checkpoint, sensed=self._frame,
                                          swum=None if bar is None else self._progress(bar))
                if bar is not None:  # the last line says what the map's title and the summary say
                    bar.set_postfix_str(f"{status}, {coverage_text(self.episode.team.coverage)}")
            finally:
                if bar is not None:
                    bar.close()
            return self._finish(status, self.episode.message)

    def swim(self, kept: bool = False) -> dict:
        """The mission from its start to its end through the same episode loop as execute(), in memory: no
        outputs (an evaluation keeps its own record). The summary; the episode and its log stay on self.
        With `kept`, checkpointed in self.out as execute() checkpoints, continued from the checkpoint there
        when it is this mission's (begun afresh when there is none, another mission's or a damaged one),
        and the folder removed at the end: a stopped evaluation loses at most `output.checkpoint_every`
        periods of a long run."""
        from .summary import summarise

        self.segment_start = time.perf_counter()
        self.saved_at = self._continue() if kept else self._fresh()
        status = self.episode.run(before=self._checkpoint if kept else None)
        summary = summarise(self, status, self.episode.message,
                            self.wall_before + time.perf_counter() - self.segment_start)
        if kept:
            shutil.rmtree(self.out, ignore_errors=True)
        return summary

    def _continue(self) -> int:
        """The checkpoint in self.out if it is this mission's, else a fresh start in an emptied folder."""
        try:
            return self._load()
        except RunError:
            shutil.rmtree(self.out, ignore_errors=True)
            return self._fresh()

    def _fresh(self) -> int:
        self.episode = self._episode(make_body(self.scene)).start()
        self.wall_before = 0.0
        return 0

    def _prepare_folder(self, resume: bool, force: bool = False) -> None:
        refuse_finished(self.out, resume, force)  # again under the lock: another run may have just finished
        generations = self.checkpoints.generations()
        if resume and not generations:
            raise RunError(f"--resume: {self.out} holds no checkpoint to resume")
        if not resume and generations and not force:
            raise RunError(f"--out {self.out}: holds an unfinished run (checkpoint at decision {generations[0]}); "
                           "pass --resume to continue it, --force to start afresh, or give another --out")
        if force:
            shutil.rmtree(self.out / CHECKPOINT, ignore_errors=True)
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        if not resume:
            for name in OUTPUTS:  # a finished run's outputs in this folder are replaced, never mixed
                (self.out / name).unlink(missing_ok=True)
            for stale in self.frames_dir.glob("*.npy"):
                stale.unlink()
        write_text(self.out / "mission.resolved.yaml", self.resolved)

    def _checkpoint(self, episode: Episode) -> None:
        """Before the decision at the current state, every checkpoint_every periods: the body, the log,
        the navigator and the controller (Episode.save_state)."""
        k = episode.log.decisions
        if k - self.saved_at < self.checkpoint_decisions:
            return
        wall = self.wall_before + time.perf_counter() - self.segment_start
        self.checkpoints.write(k, {"body.npz": episode.body.save,
                                   "state.npz": lambda path: episode.save_state(path, wall)},
                               {"decision": k, "t_over_T": episode.body.time / PERIOD, "mission_sha256": self.hash})
        self.saved_at = k

    def _load(self) -> int:
        checkpoint = self.checkpoints.latest()
        if checkpoint is None:
            raise RunError(f"--resume: {self.out} holds no checkpoint to resume")
        meta = checkpoint.meta
        if meta.get("mission_sha256") != self.hash:
            raise RunError(f"--resume: the mission (or --seed) differs from the one checkpointed in {self.out}; "
                           "resume with the same mission (only limits.periods may grow), or use another --out")
        if float(meta.get("t_over_T", 0.0)) > self.spec.limits.periods:
            raise RunError(f"--resume: limits.periods = {self.spec.limits.periods:g} lies before the checkpoint "
                           f"at {meta['t_over_T']:g} T")
        try:
            self.episode = self._episode(load_body(self.scene, checkpoint.paths["body.npz"]))
            self.episode.restore(checkpoint.paths["state.npz"])
        except (OSError, ValueError, KeyError) as e:
            raise RunError(f"--resume: the checkpoint in {self.out / CHECKPOINT} is damaged ({e})") from None
        self.wall_before = self.episode.log.wall_seconds
        return self.episode.log.decisions

    def _frame(self, episode: Episode, decision) -> None:
        k = episode.log.decisions
        if self.fluid and self.spec.output.record and k % self.spec.output.vorticity_every == 0:
            write_npy(self.frames_dir / f"vort-{k:07d}.npy", episode.body.vorticity())

    def _bar(self):
        if not self.progress_enabled:
            return None
        from tqdm import tqdm

        # the bar and its time left count to the period limit: a mission that arrives or comes home ends sooner
        return tqdm(total=self.spec.limits.periods, initial=self.episode.body.time / PERIOD, unit="T",
                    file=sys.stderr, desc=self.spec.name, dynamic_ncols=True, leave=True,
                    bar_format="{desc}: {n:.1f} of at most {total:g} T |{bar}| {elapsed}, "
                               "to the limit {remaining}{postfix}")

    @staticmethod
    def _progress(bar):
        def update(episode: Episode, decisions, actions) -> None:
            bar.update(episode.body.time / PERIOD - bar.n)
            coverage = coverage_text(episode.team.coverage)
            if episode.n == 1:
                action = actions[0]
                bar.set_postfix_str(f"{decisions[0].mode}, {f'A{action}' if action >= 0 else 'kinematic'}, {coverage}",
                                    refresh=False)
                return
            # a team: each bell's mode in a word, then what they have seen together
            modes = " ".join(t.status or (d.mode if d is not None else "") for t, d in zip(episode.log.tracks, decisions))
            bar.set_postfix_str(f"{episode.n} bells: {modes}, {coverage}", refresh=False)
        return update

    # --- the end ------------------------------------------------------------------------------
    def _finish(self, status: str, message: str | None) -> dict:
        from .recording import write_recording
        from .summary import summarise, trajectory_columns

        wall = self.wall_before + time.perf_counter() - self.segment_start
        summary = summarise(self, status, message, wall)
        write_csv(self.out / "trajectory.csv", trajectory_columns(self))
        if self.spec.output.map:
            tracks = [np.array(t.rows)[:, [COL["centre_x"], COL["centre_y"]]] for t in self.log.tracks]
            team = f", {len(tracks)} bells" if len(tracks) > 1 else ""
            title = (f"{self.spec.name}{team}: {status}, {summary['t_over_T']:.1f} T, "
                     f"{coverage_text(summary['coverage'])}")
            outputs.map_png(self.out / "map.png", self.scene.world, tracks, self.seen_points(),
                            self.scene.starts, self.scene.targets, title, not self.fluid)
        if self.spec.output.record:
            write_recording(self, self.out / "recording.rrd", summary)
        write_json(self.out / "summary.json", summary)
        shutil.rmtree(self.out / CHECKPOINT, ignore_errors=True)
        return summary

    def seen_points(self) -> np.ndarray:
        return self.episode.navigator.sensor.markers.points[self.log.seen_at >= 0]
