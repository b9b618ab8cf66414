"""The shipped missions: every file validates (fast); the real-fluid ones reach their targets (slow)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jellymission.cli import main

MISSIONS = Path(__file__).resolve().parents[1] / "missions"
SHIPPED = sorted(MISSIONS.glob("*.yaml"))


def test_the_paper_scenarios_are_shipped():
    assert {p.stem for p in SHIPPED} >= {"quickstart", "single_obstacle", "external_flow", "cave_exploration",
                                         "cave_exploration_kinematic"}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_mission_validates_and_says_what_it_shows(path, capsys):
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err
    header = path.read_text().splitlines()[0]
    assert header.startswith(f"# {path.stem}:")
    assert "2 cores" in path.read_text().split("\nname:")[0]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["quickstart", "single_obstacle", "external_flow"])
def test_real_fluid_mission_reaches_its_target(name, tmp_path):
    assert main(["run", str(MISSIONS / f"{name}.yaml"), "--out", str(tmp_path / name), "--no-progress"]) == 0
    summary = json.loads((tmp_path / name / "summary.json").read_text())
    assert summary["reached"] and summary["status"] == "arrived" and summary["dynamics"] == "fluid"


@pytest.mark.slow
def test_kinematic_cave_twin_explores_the_fork_and_comes_home(tmp_path):
    out = tmp_path / "twin"
    assert main(["run", str(MISSIONS / "cave_exploration_kinematic.yaml"), "--out", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["coverage"] == 1.0 and summary["returned_home"] and summary["preview_only"]
