"""A mission end to end on a small grid: the outputs, the recording read back, and a run killed with
SIGKILL and resumed that ends exactly as an unbroken one."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from mission_helpers import ROOT, cli, tiny, write

from jellymission import controllers
from jellymission.cli import main
from jellymission.controllers import Controller
from jellymission.controllers.loader import NAMES
from jellymission.mission import Mission
from jellymission.mission.recording import APPLICATION
from jellymission.mission.run import MissionRun
from jellymission.mission.summary import COLUMNS, SUMMARY

SUMMARY_KEYS = {"reached", "t_over_T", "path_length_d0", "min_wall_distance_d0", "coverage", "returned_home",
                "actions", "wall_seconds"}
ENTITIES = {
    "/map/world/boundary": "LineStrips2D", "/map/seen": "Points2D", "/map/maze": "Image", "/map/path": "LineStrips2D",
    "/map/pilot": "Points2D", "/map/target": "Points2D", "/map/trajectory": "LineStrips2D",
    "/map/swimmer/bell": "LineStrips2D", "/map/swimmer/force": "Arrows2D", "/series/torque": "Scalars",
    "/series/action": "Scalars", "/series/reward": "Scalars", "/series/distance_d0": "Scalars",
    "/map/vorticity": "EncodedImage", "/log/events": "TextLog",
}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny")
    mission = Mission.from_yaml(write(folder / "tiny.yaml", tiny()))
    summary = mission.run(folder / "out")
    return folder / "out", summary


def test_outputs_are_written_and_consistent(finished):
    out, summary = finished
    assert sorted(p.name for p in out.iterdir() if p.name != ".lock") == ["map.png", "mission.resolved.yaml", "recording.rrd",
                                                     "summary.json", "trajectory.csv"]
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(summary))
    assert SUMMARY_KEYS <= set(on_disk)
    assert list(on_disk) == list(SUMMARY)  # every key, in the order the outputs reference gives
    assert on_disk["crossings"] is None and on_disk["note"] is None and on_disk["min_bell_wall_gap_d0"] > 0
    assert on_disk["solver"]["stepping"] == "fast" and on_disk["solver"]["grid"] == 64
    assert on_disk["solver"]["coupling"] == "predicted" and on_disk["solver"]["dt"] == pytest.approx(1e-2)
    assert on_disk["t_over_T"] == pytest.approx(3.0)  # the period limit: 3 T do not reach this target
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == [c for c in COLUMNS if c != "swimmer"]  # a team of one has no swimmer column
    assert len(rows) == on_disk["decisions"] + 1 == 13
    assert sum(on_disk["actions"].values()) == on_disk["decisions"]
    # the trajectory's path length is the summary's
    xy = np.array([[float(r["x"]), float(r["y"])] for r in rows])
    assert np.sum(np.hypot(*np.diff(xy, axis=0).T)) / 0.1 == pytest.approx(on_disk["path_length_d0"])
    assert (out / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    resolved = (out / "mission.resolved.yaml").read_text()
    assert "box: 0.8" in resolved and "stepping: fast" in resolved


def test_recording_reads_back_with_its_entities_and_timelines(finished):
    from rerun.chunk import RrdReader

    out, _ = finished
    reader = RrdReader(out / "recording.rrd")
    assert [s.application_id for s in reader.recordings()] == [APPLICATION]
    assert reader.blueprints(), "no default blueprint in the recording"
    found: dict[str, set] = {}
    timelines = set()
    for chunk in reader.stream():
        names = {f.name.split(":")[0] for f in chunk.to_record_batch().schema if ":" in f.name}
        found.setdefault(chunk.entity_path, set()).update(names)
        timelines.update(chunk.timeline_names)
    for entity, archetype in ENTITIES.items():
        assert archetype in found.get(entity, set()), f"{entity} has no {archetype}: {found.get(entity)}"
    assert {"decision", "sim_time"} <= timelines


def test_the_recording_gives_every_view_what_it_needs(finished):
    """What rerun's viewer needs to show each panel: no entity with both static and timed rows (its text-log
    view then shows nothing), every panel's entities present with timed rows, the vorticity drawn under
    the map's lines with its own draw order, the events at their decisions."""
    from rerun.chunk import RrdReader

    from jellymission.mission.recording import SERIES, VORTICITY

    out, _ = finished
    static, timed, columns, events = set(), set(), {}, []
    for chunk in RrdReader(out / "recording.rrd").stream():
        if chunk.entity_path.startswith("/__"):
            continue
        (static if chunk.is_static else timed).add(chunk.entity_path)
        batch = chunk.to_record_batch()
        columns.setdefault(chunk.entity_path, set()).update(batch.schema.names)
        if chunk.entity_path == "/log/events":
            events += [(k, text[0]) for k, text in zip(batch.column("decision").to_pylist(),
                                                       batch.column("TextLog:text").to_pylist())]
    assert not static & timed, f"entities with static and timed rows: {static & timed}"
    for entity in [e.removesuffix("/**") for contents in SERIES.values() for e in contents] + ["/log/events"]:
        assert any(t == entity or t.startswith(entity + "/") for t in timed), entity
    assert {e for e in VORTICITY if "*" not in e and e != "/map"} <= static | timed
    assert "EncodedImage:draw_order" in columns["/map/vorticity"]
    assert (0, "target at 0.00 T") in events and any(text.startswith("force arrows") for _, text in events)


def test_an_unfinished_run_is_not_overwritten_without_resume(tmp_path, capsys):
    path = write(tmp_path / "m.yaml", tiny(limits={"periods": 1}))
    out = tmp_path / "out"
    (out / ".checkpoint").mkdir(parents=True)
    manifest = out / ".checkpoint" / "manifest-0000004.json"
    manifest.write_text('{"generation": 4, "meta": {"t_over_T": 1.0}, "files": {}}')
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert manifest.exists()


def test_killed_run_resumes_to_the_unbroken_result(tmp_path):
    """SIGKILL after the first checkpoint, --resume, and the summary and trajectory are an unbroken run's."""
    mission = tiny(limits={"periods": 6}, output={"checkpoint_every": 0.5, "vorticity_every": 3})
    path = write(tmp_path / "m.yaml", mission)
    unbroken = tmp_path / "unbroken"
    assert cli("run", path, "--out", unbroken, "--no-progress").returncode == 0

    broken = tmp_path / "broken"
    command = [sys.executable, "-m", "jellymission.cli", "run", str(path), "--out", str(broken), "--no-progress"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and process.poll() is None:
        if max(checkpointed(broken), default=0) >= 6:
            break
        time.sleep(0.01)
    assert process.poll() is None, "the run ended before it could be killed"
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not (broken / "summary.json").exists()
    killed_at = max(checkpointed(broken))
    assert 6 <= killed_at < 24

    resumed = cli("run", path, "--out", broken, "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    a = json.loads((unbroken / "summary.json").read_text())
    b = json.loads((broken / "summary.json").read_text())
    for timing in ("wall_seconds", "wall_seconds_per_period"):
        a.pop(timing), b.pop(timing)
    assert a == b
    assert (unbroken / "trajectory.csv").read_text() == (broken / "trajectory.csv").read_text()
    assert not (broken / ".checkpoint").exists()


def test_resume_refuses_another_mission(tmp_path, capsys):
    path = write(tmp_path / "m.yaml", tiny(limits={"periods": 1}, output={"checkpoint_every": 0.25}))
    first = tmp_path / "first"
    with pytest.raises(KeyboardInterrupt):
        MissionRun(mission_of(path).scene, SamplingController(stop_after=3), first, mission_of(path).resolved(),
                   False).execute()
    assert main(["run", str(path), "--out", str(first), "--no-progress", "--resume", "--seed", "7"]) == 2
    assert "differs" in capsys.readouterr().err


def test_a_world_anywhere_in_the_plane_runs_in_the_box_frame(tmp_path):
    """The fluid box starts at the domain's corner: a world drawn at negative coordinates swims as the same
    world drawn from the origin, shifted."""
    shift = np.array([-0.4, -0.3])
    plain = tiny(limits={"periods": 1}, output={"record": False, "map": False})
    moved = tiny(limits={"periods": 1}, output={"record": False, "map": False},
                 swimmer={"start": list(np.add([0.4, 0.25], shift)), "heading": 90},
                 world={"domain": [-0.4, -0.3, 0.4, 0.5],
                        "obstacles": [{"circle": {"centre": list(np.add([0.4, 0.45], shift)), "radius": 0.06}}]},
                 target=list(np.add([0.45, 0.62], shift)))
    a = Mission.from_dict(plain, tmp_path).run(tmp_path / "a")
    b = Mission.from_dict(moved, tmp_path).run(tmp_path / "b")
    assert a["solver"]["origin"] == [0.0, 0.0] and b["solver"]["origin"] == pytest.approx(list(shift))
    assert np.allclose(np.array(b["final_position"]) - shift, a["final_position"], atol=1e-6)
    assert a["actions"] == b["actions"]


def checkpointed(out) -> list[int]:
    """The decisions of the checkpoint generations in a run folder."""
    return [int(p.stem.split("-")[1]) for p in (out / ".checkpoint").glob("manifest-*.json")]


def mission_of(path) -> Mission:
    return Mission.from_yaml(path)


class SamplingController(Controller):
    """A controller with hidden state (its random generator), as a sampling learned policy has."""

    name = "sampling"

    def __init__(self, stop_after=None):
        self.rng = np.random.default_rng(5)
        self.calls, self.stop_after = 0, stop_after

    def reset(self):
        self.rng = np.random.default_rng(5)

    def act(self, rows, target, path=None, clearance=None):
        self.calls += 1
        if self.stop_after is not None and self.calls > self.stop_after:
            raise KeyboardInterrupt  # stands in for the run being stopped mid-way
        return int(self.rng.integers(4))

    def state(self):
        return {"rng": np.array(json.dumps(self.rng.bit_generator.state))}

    def restore(self, state):
        self.rng.bit_generator.state = json.loads(str(state["rng"]))


def test_a_controller_with_hidden_state_resumes_exactly(tmp_path):
    from jellymission.mission.run import MissionRun

    mission = Mission.from_dict(tiny(limits={"periods": 2}, output={"checkpoint_every": 0.5, "record": False}),
                                tmp_path)
    resolved = mission.resolved()
    whole = MissionRun(mission.scene, SamplingController(), tmp_path / "whole", resolved, False).execute()
    with pytest.raises(KeyboardInterrupt):
        MissionRun(mission.scene, SamplingController(stop_after=5), tmp_path / "cut", resolved, False).execute()
    resumed = MissionRun(mission.scene, SamplingController(), tmp_path / "cut", resolved, False).execute(resume=True)
    assert resumed["chosen_actions"] == whole["chosen_actions"]
    assert (tmp_path / "cut" / "trajectory.csv").read_text() == (tmp_path / "whole" / "trajectory.csv").read_text()


def test_a_learned_policy_file_drives_a_mission_and_its_sensor_must_match(tmp_path, capsys):
    """`policy: some.pt` goes through jellymission.learning's load_controller (an untrained network here:
    this checks the wiring, not the policy)."""
    torch = pytest.importorskip("torch")
    from jellymission.controllers.policy import save_policy
    from jellymission.learning import sac

    torch.manual_seed(0)
    network = sac.mlp(15, 4, 16)
    trained = sac.Trained(network, sac.Normaliser(np.zeros(15), np.ones(15)), [], 0.0, sac.SACConfig(hidden=16))
    save_policy(tmp_path / "policy.pt", trained, "force15", "pressure_skin")
    # checkpoints at every decision: a policy's checkpoint holds its (empty) controller state
    mission = tiny(limits={"periods": 1}, output={"record": False, "map": False, "checkpoint_every": 0.25},
                   policy="policy.pt")
    path = write(tmp_path / "m.yaml", mission)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["policy"]["name"] == "policy" and summary["decisions"] == 4
    capsys.readouterr()
    other = write(tmp_path / "l.yaml", {**mission, "swimmer": {**mission["swimmer"], "sensor": "lagrangian"}})
    assert main(["validate", str(other)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("error: policy:") and "lagrangian" in line


def test_a_run_resumed_with_a_later_period_limit_equals_an_unbroken_one(tmp_path):
    """Only the period limit may change on --resume: it says when to stop, nothing else."""
    from jellymission.mission.run import MissionRun

    def mission(periods):
        m = Mission.from_dict(tiny(limits={"periods": periods}, output={"checkpoint_every": 0.5, "record": False,
                                                                        "map": False}), tmp_path)
        return m, m.resolved()

    long_mission, long_text = mission(3)
    short_mission, short_text = mission(2)
    whole = MissionRun(long_mission.scene, SamplingController(), tmp_path / "whole", long_text, False).execute()
    with pytest.raises(KeyboardInterrupt):
        MissionRun(short_mission.scene, SamplingController(stop_after=5), tmp_path / "cut", short_text, False).execute()
    resumed = MissionRun(long_mission.scene, SamplingController(), tmp_path / "cut", long_text, False).execute(
        resume=True)
    assert resumed["t_over_T"] == whole["t_over_T"] == 3.0
    assert (tmp_path / "cut" / "trajectory.csv").read_text() == (tmp_path / "whole" / "trajectory.csv").read_text()


def test_mpc_drives_a_mission_with_the_path(tmp_path, monkeypatch):
    """`policy: mpc` gets the planner's path, the seen-obstacle clearance and the nearest seen boundary
    point at each choice (the wiring of Controller.steer in the episode loop) and swims."""
    from jellymission.controllers import mpc as mpc_module

    seen = []
    choose = mpc_module.MPCController.choose

    def spy(self, motion, past, psi, centre, target, path=None, clearance=None, nearest=None):
        seen.append((len(path), clearance(np.atleast_2d(centre))[0], nearest(np.atleast_2d(centre))[0]))
        return choose(self, motion, past, psi, centre, target, path, clearance, nearest)

    monkeypatch.setattr(mpc_module.MPCController, "choose", spy)
    mission = tiny(limits={"periods": 2}, output={"record": False, "map": False}, policy="mpc")
    path = write(tmp_path / "m.yaml", mission)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["policy"]["name"] == "mpc" and summary["decisions"] == 8
    assert len(seen) == 2 and all(n >= 2 and c > 0 for n, c, _ in seen)  # one choice a period
    # the one obstacle, a circle of radius 0.06 at (0.4, 0.45), is in sight from the start
    assert all(np.hypot(*(near - [0.4, 0.45])) == pytest.approx(0.06, abs=1e-3) for *_, near in seen)


@pytest.mark.parametrize("name", NAMES)
def test_every_shipped_controller_saves_and_restores_its_checkpoint_state(name):
    controller = controllers.load(name)
    state = controller.state()
    assert isinstance(state, dict)
    controller.restore(state)


def test_a_finished_run_is_refused_unless_forced(tmp_path, capsys):
    """A second run into a finished run's folder changes nothing and says how to go on; --force replaces it."""
    mission = write(tmp_path / "m.yaml", tiny(limits={"periods": 1}, output={"record": False, "map": False}))
    out = tmp_path / "out"
    assert main(["run", str(mission), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    lines = []
    for extra in ([], ["--resume", "--force"]):
        assert main(["run", str(mission), "--out", str(out), "--no-progress", *extra]) == 2
        lines += capsys.readouterr().err.strip().splitlines()
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert lines == [f"error: --out {out}: holds a finished run (mission 'tiny', period_limit at 1 T); pass --force "
                     "to replace it, or give another --out",
                     "error: --resume, --force: give one (--resume continues a checkpointed run, --force replaces it)"]
    assert main(["run", str(mission), "--out", str(out), "--no-progress", "--force"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "period_limit"
    assert json.loads((out / "summary.json").read_text())["wall_seconds"] != json.loads(before["summary.json"])["wall_seconds"]
