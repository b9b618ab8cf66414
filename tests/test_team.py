"""A team of bells in one fluid: the repulsion between bodies, the team swimmer and its checkpoint, team
missions refused or run end to end (kinematic and fluid), and a team run killed and resumed that ends
exactly as an unbroken one. The planning side (pooled maps, split frontiers) is tests/test_team_planning.py."""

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

from jellymission.errors import MissionError
from jellymission.mission import Mission
from jellymission.scales import D0
from jellymission.swimmer.flow import FlowParameters
from jellymission.swimmer.swimmer import Swimmer
from solvers.contact import push_apart

FLOW = FlowParameters(resolution=8, box=0.8, contact=1.0)


def test_two_bodies_within_reach_are_pushed_apart_and_beyond_it_nothing_changes():
    a = np.array([[0.0, 0.0], [0.0, 0.01]])
    b = np.array([[0.02, 0.0], [0.5, 0.5]])
    fa, fb = np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0, 2.0], [0.0, 0.0]])
    pa, pb = push_apart(a, b, fa, fb, 0.03, 1.0)
    assert (pa, pb) == (2, 1)  # both of a's markers are within 0.03 of b's first; only b's first of a's
    assert fa[0, 0] < 1.0 and fa[1, 0] < 0.0  # a's markers pushed in -x, away from b
    assert fb[0, 0] > 0.0 and fb[1].tolist() == [0.0, 0.0]  # b's near marker pushed in +x, its far one not
    far = b + 1.0
    fa2, fb2 = np.ones((2, 2)), np.ones((2, 2))
    assert push_apart(a, far, fa2, fb2, 0.03, 1.0) == (0, 0)
    assert (fa2 == 1.0).all() and (fb2 == 1.0).all()


def test_a_team_of_one_is_the_one_bell_bit_for_bit():
    one = Swimmer((0.4, 0.3), np.pi / 2, FLOW)
    team = Swimmer(np.array([[0.4, 0.3]]), [np.pi / 2], FLOW)
    for action in (0, 0, 1, 3):
        r1, (r2,) = one.decide(action), team.decide_all([action])
        assert np.array_equal(r1.as_row(), r2.as_row())
    assert np.array_equal(one.sim.u, team.sim.u)


def test_bells_side_by_side_swim_and_the_checkpoint_continues_bit_for_bit(tmp_path):
    team = Swimmer(np.array([[0.3, 0.3], [0.5, 0.3]]), [np.pi / 2, np.pi / 2], FLOW)
    for _ in range(4):
        team.decide_all([0, 0])
    team.save(tmp_path / "team.npz")
    resumed = Swimmer.load(tmp_path / "team.npz")
    assert [b.body.name for b in resumed.bells] == ["bell", "bell1"]
    for actions in ([0, 1], [0, 0], [2, 0]):
        a, b = team.decide_all(actions), resumed.decide_all(actions)
        assert all(np.array_equal(x.as_row(), y.as_row()) for x, y in zip(a, b))
    lifts = [h[-1].centre[1] - 0.3 for h in team.histories]
    assert min(lifts) > 0.1 * D0  # both swam forward from rest, in one fluid
    assert [len(h) for h in resumed.histories] == [7, 7]


def test_a_start_within_the_kernel_width_of_another_bell_is_refused():
    with pytest.raises(Exception, match="bell 0"):
        Swimmer(np.array([[0.3, 0.3], [0.3 + 1.02 * D0, 0.3]]), [np.pi / 2, np.pi / 2], FLOW)


def team_mission(**changes) -> dict:
    """Two bells side by side in the tiny mission's box, each with its own target."""
    mission = tiny(swimmer=None, target=None, world={}, limits={"periods": 3},
                   output={"checkpoint_every": 0.5, "vorticity_every": 3})
    mission["swimmers"] = [{"start": [0.3, 0.25], "heading": 90, "target": [0.3, 0.6]},
                           {"start": [0.5, 0.25], "heading": 90, "target": [0.5, 0.6]}]
    mission.update(changes)
    return mission


def test_validate_refuses_bells_that_overlap_or_touch_one_line_each(tmp_path):
    mission = team_mission()
    mission["target"] = [0.4, 0.6]  # shared by the bells that give none
    mission["swimmers"] += [{"start": [0.3, 0.25]}, {"start": [0.5 + 1.05 * D0, 0.25]}]
    done = cli("validate", write(tmp_path / "m.yaml", mission))
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 2, done.stderr
    assert "swimmers.2.start" in lines[0] and "overlaps bell 0" in lines[0]
    assert "swimmers.3.start" in lines[1] and "of bell 1" in lines[1] and "contact distance" in lines[1]


@pytest.mark.parametrize("change, field", [({"swimmer": {"start": [0.4, 0.4]}}, "swimmers: give swimmer"),
                                           ({"swimmers": []}, "swimmers: List should have at least 1 item")])
def test_a_mission_gives_one_bell_or_a_team(change, field):
    with pytest.raises(MissionError, match=field):
        Mission.from_dict(team_mission(**change))


def test_the_kinematic_team_explores_the_fork_and_reports_each_bell(tmp_path):
    out = tmp_path / "out"
    done = cli("run", ROOT / "missions" / "cave_team_kinematic.yaml", "--out", out, "--no-progress")
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["bells"] == 3 and summary["status"] == "home" and summary["reached"]
    assert summary["coverage"] == 1.0 and summary["returned_home"]
    assert summary["coverage_T50"] <= summary["coverage_T90"] <= summary["explored_at_T"] <= summary["t_over_T"]
    bells = summary["swimmers"]
    assert [b["status"] for b in bells] == ["home"] * 3
    assert summary["t_over_T"] == max(b["t_over_T"] for b in bells)
    assert summary["path_length_d0"] == pytest.approx(sum(b["path_length_d0"] for b in bells))
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0])[0] == "swimmer" and [r["swimmer"] for r in rows[:4]] == ["0", "1", "2", "0"]
    assert len(rows) == 3 * (summary["decisions"] + 1)
    resolved = (out / "mission.resolved.yaml").read_text()
    assert "swimmers:" in resolved and "\nswimmer:" not in resolved
    from rerun.chunk import RrdReader

    entities = {chunk.entity_path for chunk in RrdReader(out / "recording.rrd").stream()}
    for k in range(3):
        assert {f"/map/bells/{k}/trajectory", f"/map/bells/{k}/bell", f"/map/bells/{k}/goal"} <= entities
    assert {"/map/seen", "/map/maze", "/series/coverage"} <= entities and "/map/trajectory" not in entities


def checkpointed(out) -> list[int]:
    return [int(p.stem.split("-")[1]) for p in (out / ".checkpoint").glob("manifest-*.json")]


def test_a_team_in_the_fluid_killed_and_resumed_ends_as_the_unbroken_run(tmp_path):
    path = write(tmp_path / "team.yaml", team_mission())
    unbroken = tmp_path / "unbroken"
    assert cli("run", path, "--out", unbroken, "--no-progress").returncode == 0
    summary = json.loads((unbroken / "summary.json").read_text())
    assert summary["bells"] == 2 and len(summary["swimmers"]) == 2
    assert summary["min_bell_spacing_d0"] > 2 * 0.125  # never within two cells (h = d0/8) of each other
    assert summary["between_bells_steps"] == 0

    broken = tmp_path / "broken"
    command = [sys.executable, "-m", "jellymission.cli", "run", str(path), "--out", str(broken), "--no-progress"]
    process = subprocess.Popen(command, env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and process.poll() is None and max(checkpointed(broken), default=0) < 4:
        time.sleep(0.01)
    assert process.poll() is None, "the run ended before it could be killed"
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not (broken / "summary.json").exists()
    resumed = cli("run", path, "--out", broken, "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    b = json.loads((broken / "summary.json").read_text())
    for timing in ("wall_seconds", "wall_seconds_per_period"):
        summary.pop(timing), b.pop(timing)
    assert summary == b
    assert (unbroken / "trajectory.csv").read_text() == (broken / "trajectory.csv").read_text()


def test_a_team_built_in_python_runs_in_a_cave_of_ones_own(tmp_path):
    room = [(0.0, 0.0), (1.4, 0.0), (1.4, 0.9), (0.0, 0.9)]
    mission = Mission.from_dict({"name": "room", "kind": "explore", "dynamics": "kinematic",
                                 "swimmers": [{"start": [0.3, 0.3]}, {"start": [1.1, 0.3]}],
                                 "limits": {"periods": 200}, "output": {"record": False}}, cave=room)
    summary = mission.run(tmp_path / "out")
    assert summary["status"] == "home" and summary["coverage"] == 1.0 and summary["bells"] == 2


def test_a_bell_whose_trip_ends_drifts_while_the_other_swims_on():
    mission = team_mission(limits={"periods": 1.0})
    mission["swimmers"][0]["target"] = [0.3, 0.33]  # within the goal tolerance: arrived at once
    summary, run = Mission.from_dict(mission).swim()
    first, second = summary["swimmers"]
    assert first["status"] == "arrived" and first["t_over_T"] == 0.0
    assert second["status"] == "period_limit" and summary["status"] == "period_limit"
    assert set(run.log.tracks[0].modes) == {"arrived"} and first["actions"]["A3"] == 4  # drifting all along
