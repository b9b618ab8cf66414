"""The mission loop: sense -> plan (Navigator) -> pilot -> controller -> one decision -> record, until
arrival, full coverage and return home, or the period limit; with checkpoints every few periods, so
that a killed run resumed with --resume ends exactly as an unbroken one would.

A run's folder holds, while it runs, `.checkpoint/` (the last checkpoint and the vorticity frames
for the recording) and `mission.resolved.yaml`; the other outputs are written at the end.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from solvers import BlowUpError

from ..errors import ConfigError
from ..planning.controller import controller_action
from ..planning.navigator import Navigator
from ..scales import D0, PERIOD, QUARTER
from ..swimmer.state import COL, rewards
from . import outputs
from .bodies import load_body, make_body
from .scene import Scene

CHECKPOINT = ".checkpoint"
OUTPUTS = ("summary.json", "trajectory.csv", "recording.rrd", "map.png")
_EPS = 1e-9


class RunError(ConfigError):
    """A run that cannot start in this output folder (exit code 2, like bad input)."""


def mission_hash(resolved: str) -> str:
    """What a checkpoint must match to be resumed: the resolved mission less its period limit, which
    only says when to stop, so that a run may be resumed with a later limit."""
    data = yaml.safe_load(resolved)
    data.get("limits", {}).pop("periods", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode("utf-8")).hexdigest()


class MissionRun:
    def __init__(self, scene: Scene, controller, out: Path, resolved: str, progress: bool = True):
        self.scene = scene
        self.spec = scene.spec
        self.controller = controller
        self.out = Path(out)
        self.resolved = resolved
        self.hash = mission_hash(resolved)
        self.progress_enabled = progress
        self.fluid = self.spec.dynamics == "fluid"
        self.checkpoint_dir = self.out / CHECKPOINT
        self.frames_dir = self.checkpoint_dir / "frames"
        self.checkpoint_decisions = max(1, int(round(self.spec.output.checkpoint_every * PERIOD / QUARTER)))

    # --- state --------------------------------------------------------------------------------
    def _fresh(self) -> None:
        self.body = make_body(self.scene)
        self.navigator = Navigator(self.scene.world, self.scene.start, self.scene.target, self.scene.navigation)
        self.controller.reset()
        self.rows = [self.body.first_row()]
        self.shapes = [self.body.shape()]
        self.modes, self.pilots, self.goals, self.coverages, self.paths = [], [], [], [], []
        self.seen_at = np.full(len(self.navigator.seen.seen), -1, dtype=np.int64)
        self.observed_at = np.full(self.navigator.maze.size, -1, dtype=np.int64)
        self.explored_at: float | None = None
        self.events: list[tuple[int, str]] = []
        self.wall_before = 0.0

    def _save(self) -> None:
        """Checkpoint before the decision at the current state: the body, the navigator, the log so far."""
        k = len(self.rows) - 1
        generation = k
        body_path = self.checkpoint_dir / f"body-{generation:07d}.npz"
        state_path = self.checkpoint_dir / f"state-{generation:07d}.npz"
        self.body.save(body_path)
        lengths = np.array([len(p) for p in self.paths], dtype=np.int64)
        nav = {f"nav.{key}": value for key, value in self.navigator.state().items()}
        # a controller with hidden state (a sampling policy's random generator, say) may expose it
        saved = getattr(self.controller, "state", None)
        nav.update({f"ctrl.{key}": np.asarray(value) for key, value in (saved() if callable(saved) else {}).items()})
        outputs.write_npz(
            state_path, rows=np.array(self.rows), shapes=np.array(self.shapes),
            modes=np.array(self.modes, dtype=str), pilots=np.array(self.pilots).reshape(-1, 2),
            goals=np.array(self.goals).reshape(-1, 2), coverages=np.array(self.coverages),
            path_lengths=lengths, paths=np.concatenate(self.paths) if self.paths else np.zeros((0, 2)),
            seen_at=self.seen_at, observed_at=self.observed_at,
            explored_at=np.array(np.nan if self.explored_at is None else self.explored_at),
            event_at=np.array([e[0] for e in self.events], dtype=np.int64),
            event_text=np.array([e[1] for e in self.events], dtype=str),
            wall_seconds=np.array(self.wall_before + time.perf_counter() - self.segment_start), **nav)
        previous = self._manifest()
        outputs.write_json(self.checkpoint_dir / "manifest.json",
                           {"generation": generation, "decision": k, "t_over_T": self.body.time / PERIOD,
                            "mission_sha256": self.hash})
        if previous is not None and previous["generation"] != generation:
            for old in self.checkpoint_dir.glob(f"*-{previous['generation']:07d}.npz*"):
                old.unlink(missing_ok=True)

    def _manifest(self) -> dict | None:
        path = self.checkpoint_dir / "manifest.json"
        if not path.is_file():
            return None
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError):
            raise RunError(f"--resume: {path} is unreadable; remove {self.out} to start afresh") from None

    def _load(self) -> None:
        manifest = self._manifest()
        if manifest is None:
            raise RunError(f"--resume: {self.out} holds no checkpoint to resume")
        if manifest.get("mission_sha256") != self.hash:
            raise RunError(f"--resume: the mission (or --seed) differs from the one checkpointed in {self.out}; "
                           "resume with the same mission (only limits.periods may grow), or use another --out")
        if float(manifest.get("t_over_T", 0.0)) > self.spec.limits.periods:
            raise RunError(f"--resume: limits.periods = {self.spec.limits.periods:g} lies before the checkpoint "
                           f"at {manifest['t_over_T']:g} T")
        g = int(manifest["generation"])
        self._fresh()
        try:
            self.body = load_body(self.scene, self.checkpoint_dir / f"body-{g:07d}.npz")
            z = dict(np.load(self.checkpoint_dir / f"state-{g:07d}.npz", allow_pickle=False))
        except (OSError, ValueError, KeyError) as e:
            raise RunError(f"--resume: the checkpoint in {self.checkpoint_dir} is damaged ({e})") from None
        self.rows = list(z["rows"])
        self.shapes = list(z["shapes"])
        self.modes = [str(m) for m in z["modes"]]
        self.pilots, self.goals = list(z["pilots"]), list(z["goals"])
        self.coverages = [float(c) for c in z["coverages"]]
        self.paths = np.split(z["paths"], np.cumsum(z["path_lengths"])[:-1]) if len(z["path_lengths"]) else []
        self.seen_at, self.observed_at = z["seen_at"], z["observed_at"]
        explored = float(z["explored_at"])
        self.explored_at = None if np.isnan(explored) else explored
        self.events = [(int(a), str(b)) for a, b in zip(z["event_at"], z["event_text"])]
        self.wall_before = float(z["wall_seconds"])
        self.navigator.restore({key[4:]: value for key, value in z.items() if key.startswith("nav.")})
        controller_state = {key[5:]: value for key, value in z.items() if key.startswith("ctrl.")}
        if controller_state and callable(getattr(self.controller, "restore", None)):
            self.controller.restore(controller_state)

    # --- the loop -----------------------------------------------------------------------------
    def execute(self, resume: bool = False) -> dict:
        self.segment_start = time.perf_counter()
        self._prepare_folder(resume)
        if resume:
            self._load()
        else:
            self._fresh()
        status, message = self._loop()
        return self._finish(status, message)

    def _prepare_folder(self, resume: bool) -> None:
        if resume and not (self.checkpoint_dir / "manifest.json").exists():
            raise RunError(f"--resume: {self.out} holds no checkpoint to resume")
        if not resume and (self.checkpoint_dir / "manifest.json").exists():
            manifest = self._manifest() or {}
            raise RunError(f"--out {self.out} holds an unfinished run (checkpoint at "
                           f"{manifest.get('t_over_T', 0):.4g} T); pass --resume to continue it, or remove the folder")
        self.out.mkdir(parents=True, exist_ok=True)
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        if not resume:
            for name in OUTPUTS:  # a finished run's outputs in this folder are replaced, never mixed
                (self.out / name).unlink(missing_ok=True)
            for stale in self.frames_dir.glob("*.npy"):
                stale.unlink()
        outputs.write_text(self.out / "mission.resolved.yaml", self.resolved)

    def _loop(self) -> tuple[str, str | None]:
        limit = self.spec.limits.periods * PERIOD
        bar = self._bar()
        vorticity_every = self.spec.output.vorticity_every
        want_frames = self.fluid and self.spec.output.record
        saved_at = len(self.rows) - 1
        try:
            while True:
                k = len(self.rows) - 1
                if k - saved_at >= self.checkpoint_decisions:
                    self._save()
                    saved_at = k
                position = self.rows[k][[COL["centre_x"], COL["centre_y"]]]
                decision = self._decide(k, position)
                if want_frames and k % vorticity_every == 0:
                    outputs.write_npy(self.frames_dir / f"vort-{k:07d}.npy", self.body.vorticity())
                if decision.pilot is None:
                    return ("home" if decision.mode == "arrived" and self.scene.target is None else decision.mode), None
                if self.body.time >= limit - _EPS:
                    return "period_limit", None
                action = controller_action(self.controller, self.rows, decision) if self.fluid else -1
                try:
                    self.rows.append(self.body.step(action, decision.pilot))
                except BlowUpError as e:
                    return "blew_up", str(e)
                self.shapes.append(self.body.shape())
                if bar is not None:
                    bar.update(self.body.time / PERIOD - bar.n)
                    bar.set_postfix_str(f"{decision.mode}, {f'A{action}' if action >= 0 else 'kinematic'}, "
                                        f"coverage {decision.coverage:.0%}", refresh=False)
        finally:
            if bar is not None:
                bar.close()

    def _decide(self, k: int, position: np.ndarray):
        before = self.navigator.mode
        decision = self.navigator.decide(position)
        fresh = (self.seen_at < 0) & self.navigator.seen.seen
        self.seen_at[fresh] = k
        self.observed_at[(self.observed_at < 0) & self.navigator.maze.observed] = k
        t = self.body.time / PERIOD
        if self.explored_at is None and self.navigator.seen.complete:
            self.explored_at = t
            self.events.append((k, f"whole boundary seen at {t:.2f} T"))
        if decision.mode != before or k == 0:
            self.events.append((k, f"{decision.mode} at {t:.2f} T"))
        self.modes.append(decision.mode)
        nan2 = np.full(2, np.nan)
        self.pilots.append(nan2 if decision.pilot is None else np.asarray(decision.pilot, float))
        self.goals.append(nan2 if decision.goal is None else np.asarray(decision.goal, float))
        self.coverages.append(decision.coverage)
        self.paths.append(np.asarray(decision.path, float).reshape(-1, 2))
        return decision

    def _bar(self):
        if not self.progress_enabled:
            return None
        from tqdm import tqdm

        return tqdm(total=self.spec.limits.periods, initial=self.body.time / PERIOD, unit="T", file=sys.stderr,
                    desc=self.spec.name, dynamic_ncols=True, leave=False,
                    bar_format="{desc}: {n:.1f}/{total:.0f} T |{bar}| {elapsed}<{remaining}{postfix}")

    # --- the end ------------------------------------------------------------------------------
    def _finish(self, status: str, message: str | None) -> dict:
        from .recording import write_recording
        from .summary import summarise, trajectory_columns

        wall = self.wall_before + time.perf_counter() - self.segment_start
        summary = summarise(self, status, message, wall)
        outputs.write_csv(self.out / "trajectory.csv", trajectory_columns(self))
        if self.spec.output.map:
            track = np.array(self.rows)[:, [COL["centre_x"], COL["centre_y"]]]
            title = (f"{self.spec.name}: {status}, {summary['t_over_T']:.1f} T, coverage {summary['coverage']:.0%}")
            outputs.map_png(self.out / "map.png", self.scene.world, track, self.seen_points(),
                            self.scene.start, self.scene.target, title, not self.fluid)
        if self.spec.output.record:
            write_recording(self, self.out / "recording.rrd", summary)
        outputs.write_json(self.out / "summary.json", summary)
        shutil.rmtree(self.checkpoint_dir, ignore_errors=True)
        return summary

    def seen_points(self) -> np.ndarray:
        return self.navigator.sensor.markers.points[self.seen_at >= 0]

    def rewards(self) -> np.ndarray:
        """Reward of each transition k -> k+1 towards the pilot of decision k (fluid runs), else NaN."""
        out = np.full(len(self.rows), np.nan)
        if not self.fluid:
            return out
        rows = np.array(self.rows)
        for k in range(len(rows) - 1):
            r, _ = rewards(rows[k:k + 2], self.pilots[k])
            out[k + 1] = r[0]
        return out

    def distances(self) -> np.ndarray:
        """Distance from the mass centre to the goal of the decision at each state, in d0."""
        rows = np.array(self.rows)
        centres = rows[:, [COL["centre_x"], COL["centre_y"]]]
        goals = np.array(self.goals[:len(rows)])
        if len(goals) < len(rows):
            goals = np.vstack([goals, np.full((len(rows) - len(goals), 2), np.nan)])
        return np.hypot(*(goals - centres).T) / D0
