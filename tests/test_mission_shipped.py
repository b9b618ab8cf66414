"""The shipped missions: every file validates (fast); the real-fluid ones reach their targets (slow)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jellymission.cli import main
from jellymission.mission import Mission

MISSIONS = Path(__file__).resolve().parents[1] / "missions"
SHIPPED = sorted(MISSIONS.glob("*.yaml"))


def test_the_paper_scenarios_are_shipped():
    assert {p.stem for p in SHIPPED} >= {"quickstart", "single_obstacle", "external_flow", "cave_exploration",
                                         "cave_exploration_kinematic"}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_mission_validates_and_its_resolved_form_reruns_it(path, capsys, tmp_path):
    """Every shipped file validates, and the resolved mission a run writes is itself a valid mission that
    resolves to the same text: `jellymission run mission.resolved.yaml` repeats the run."""
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err
    assert path.read_text().splitlines()[0].startswith(f"# {path.stem}:")
    resolved = Mission.from_yaml(path).resolved()
    again = tmp_path / "mission.resolved.yaml"
    again.write_text(resolved)
    assert Mission.from_yaml(again).resolved() == resolved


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
