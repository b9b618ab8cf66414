"""Faults a long run meets, injected: a second writer on the folder, an --out that is a file, a damaged
newest checkpoint, SIGTERM, and (slow) SIGKILL at random moments, for missions and campaigns."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mission_helpers import ROOT, cli, tiny, write

from jellymission.cli import main
from jellymission.controllers import HeadingController
from jellymission.mission import Mission
from jellymission.mission.run import MissionRun

ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def generations(out: Path) -> list[int]:
    return sorted(int(p.stem.split("-")[1]) for p in (out / ".checkpoint").glob("manifest-*.json"))


class StopsAfter(HeadingController):
    """The heading rule, stopped (as by Ctrl-C) at its n-th call."""

    def __init__(self, calls: int):
        super().__init__()
        self.left = calls

    def act(self, rows, target, path=None, clearance=None):
        self.left -= 1
        if self.left < 0:
            raise KeyboardInterrupt
        return super().act(rows, target)


def outputs(out: Path) -> tuple[dict, str]:
    summary = json.loads((out / "summary.json").read_text())
    for timing in ("wall_seconds", "wall_seconds_per_period"):
        summary.pop(timing)
    return summary, (out / "trajectory.csv").read_text()


@pytest.fixture(scope="module")
def mission_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("faults")
    # the rule, as StopsAfter steers: the run it interrupts must be the one its resume continues
    return write(folder / "m.yaml", tiny(limits={"periods": 3}, output={"checkpoint_every": 0.5, "record": False},
                                       policy="heading"))


@pytest.fixture(scope="module")
def unbroken(mission_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("unbroken") / "run"
    assert main(["run", str(mission_file), "--out", str(out), "--no-progress"]) == 0
    return outputs(out)


def interrupted(mission_file: Path, out: Path, calls: int = 9) -> list[int]:
    """A run of the mission stopped after `calls` decisions, leaving its checkpoints in `out`."""
    mission = Mission.from_yaml(mission_file)
    with pytest.raises(KeyboardInterrupt):
        MissionRun(mission.scene, StopsAfter(calls), out, mission.resolved(), False).execute()
    return generations(out)


def test_a_second_writer_is_refused_and_changes_nothing(mission_file, tmp_path, capsys):
    out = tmp_path / "busy"
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time\nfrom pathlib import Path\n"
                               "from jellymission.rundir import hold\n"
                               f"with hold(Path({str(out)!r}), 'jellymission run other'):\n"
                               "    print('held', flush=True); time.sleep(60)"],
                              env=ENV, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        before = sorted(p.name for p in out.iterdir())
        assert main(["run", str(mission_file), "--out", str(out), "--no-progress"]) == 2
        (line,) = capsys.readouterr().err.strip().splitlines()
        assert str(out) in line and f"pid {holder.pid}" in line
        assert sorted(p.name for p in out.iterdir()) == before
    finally:
        holder.kill()
        holder.wait()
    # the holder is gone (killed, its lock never released by hand): the folder is free again
    assert main(["run", str(mission_file), "--out", str(out), "--no-progress"]) == 0


@pytest.mark.parametrize("command", ["run", "evaluate", "collect"])
def test_an_out_that_is_a_file_is_one_line_before_any_work(mission_file, tmp_path, capsys, command):
    target = tmp_path / "taken"
    target.write_text("keep me")
    campaign = ROOT / "missions" / "campaigns" / "shipped.yaml"
    args = {"run": ["run", str(mission_file)], "evaluate": ["evaluate", "heading"],
            "collect": ["collect", str(campaign)]}[command]
    out = target / "sub" if command == "collect" else target
    assert main([*args, "--out", str(out), "--no-progress"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert str(target) in line
    assert target.read_text() == "keep me" and sorted(p.name for p in tmp_path.iterdir()) == ["taken"]


@pytest.mark.parametrize("damage", ["truncate", "flip"])
def test_a_damaged_newest_checkpoint_resumes_from_the_one_before(mission_file, unbroken, tmp_path, damage):
    out = tmp_path / "run"
    kept = interrupted(mission_file, out)
    assert len(kept) == 2  # the newest generation and the one before it
    state = out / ".checkpoint" / f"{kept[-1]:07d}" / "state.npz"
    data = bytearray(state.read_bytes())
    if damage == "truncate":  # a full disk or a dying machine cuts a file short
        data = data[: len(data) // 2]
    else:  # one flipped bit in the middle of the file
        data[len(data) // 2] ^= 0x10
    state.write_bytes(bytes(data))
    resumed = cli("run", mission_file, "--out", out, "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    warnings = [line for line in resumed.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and f"generation {kept[-1]}" in warnings[0] and f"generation {kept[0]}" in warnings[0]
    assert outputs(out) == unbroken


def test_when_every_checkpoint_is_damaged_resume_refuses_in_one_line(mission_file, tmp_path):
    out = tmp_path / "run"
    for g in interrupted(mission_file, out):
        (out / ".checkpoint" / f"{g:07d}" / "body.npz").write_bytes(b"")
    resumed = cli("run", mission_file, "--out", out, "--no-progress", "--resume")
    assert resumed.returncode == 2
    (line,) = resumed.stderr.strip().splitlines()
    assert "damaged" in line and "Traceback" not in resumed.stderr


def test_sigterm_keeps_the_checkpoint_and_says_how_to_resume(mission_file, unbroken, tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen([sys.executable, "-m", "jellymission.cli", "run", str(mission_file), "--out", str(out),
                                "--no-progress"], env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and process.poll() is None and not generations(out):
        time.sleep(0.01)
    assert process.poll() is None, "the run ended before it could be terminated"
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=60) == 143
    (line,) = process.stderr.read().strip().splitlines()
    assert line.startswith("terminated") and "--resume" in line and str(out) in line
    assert cli("run", mission_file, "--out", out, "--no-progress", "--resume").returncode == 0
    assert outputs(out) == unbroken


def _kill_loop(command: list[str], resumable, rng: np.random.Generator, kills: int, cwd: Path) -> None:
    """Start the command (with --resume where there is something to resume), SIGKILL it at a random
    moment, and again, `kills` times; then let it finish."""
    for _ in range(kills):
        process = subprocess.Popen(command + (["--resume"] if resumable() else []), env=ENV, cwd=cwd,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(1.0, 6.0))  # past the interpreter's start, at any point of the work
        process.send_signal(signal.SIGKILL)
        process.wait()
    process = subprocess.run(command + (["--resume"] if resumable() else []), env=ENV, cwd=cwd, capture_output=True,
                             text=True, timeout=600)
    assert process.returncode == 0, process.stderr


@pytest.mark.slow
def test_twenty_sigkills_of_a_mission_end_as_the_unbroken_run(tmp_path):
    path = write(tmp_path / "m.yaml", tiny(limits={"periods": 12}, output={"checkpoint_every": 0.5, "record": False}))
    assert main(["run", str(path), "--out", str(tmp_path / "whole"), "--no-progress"]) == 0
    out = tmp_path / "run"
    command = [sys.executable, "-m", "jellymission.cli", "run", str(path), "--out", str(out), "--no-progress"]
    _kill_loop(command, lambda: out.exists() and bool(generations(out)), np.random.default_rng(0), 20, tmp_path)
    assert outputs(out) == outputs(tmp_path / "whole")


@pytest.mark.slow
def test_twenty_sigkills_of_a_campaign_end_as_the_unbroken_campaign(tmp_path):
    import h5py

    campaign = tmp_path / "c.yaml"
    campaign.write_text("name: tiny\nseed: 7\nepisodes: 6\ndecisions: 12\nsolver: {box: 0.8, resolution: 8, "
                        "stepping: fast}\nstart: {margin_d0: 2.5}\n")
    whole, broken = tmp_path / "whole.h5", tmp_path / "broken.h5"
    assert main(["collect", str(campaign), "--out", str(whole), "--workers", "1", "--no-progress"]) == 0
    command = [sys.executable, "-m", "jellymission.cli", "collect", str(campaign), "--out", str(broken), "--workers",
               "1", "--no-progress"]
    _kill_loop(command, lambda: broken.exists() or Path(f"{broken}.parts").exists(), np.random.default_rng(1), 20,
               tmp_path)
    with h5py.File(whole) as a, h5py.File(broken) as b:
        assert sorted(a["episodes"]) == sorted(b["episodes"])
        for key in a["episodes"]:
            assert np.array_equal(a["episodes"][key]["rows"][()], b["episodes"][key]["rows"][()])
