"""Stepping presets (jellymission/swimmer/stepping.py): named in every output, `fast` tracks `reference`."""

from pathlib import Path

import numpy as np
import pytest

from jellymission.cli import main
from jellymission.errors import ConfigError
from jellymission.scales import D0
from jellymission.studies.bench import bench_decision
from jellymission.studies.wall_study import Case
from jellymission.swimmer import FlowParameters, Swimmer
from solvers import RigidBoundary


def _beside_wall(stepping: str, periods: int = 1):
    """The bell on the coarse grid (d0/8) with a wall 1 d0 from its centre, A0 for `periods`."""
    flow = FlowParameters(resolution=8, stepping=stepping)
    h = flow.grid().h
    centre = np.array([0.8, 0.56])
    y = np.arange(0.0, flow.box, h / 2)
    swimmer = Swimmer(centre, np.pi / 2, flow, rigids=[RigidBoundary("wall", np.c_[np.full_like(y, centre[0] + D0), y])])
    heading = swimmer.bell.heading()
    rows = np.array([swimmer.decide(0).as_row() for _ in range(4 * periods)])
    return rows, np.degrees(swimmer.bell.heading() - heading), centre


def test_fast_beside_a_wall_tracks_reference_over_one_period():
    # measured on d0/8 (two-solve implicit 1e-2 against explicit 1e-3; the one-solve coupling passes too): distance 0.25% apart, heading
    # change 0.062 and 0.090 degrees, quarter-averaged skin force within 5% of its peak and the
    # first quarter's skin torque within 3%; the bounds leave about a factor two of margin
    ref, turn_ref, start = _beside_wall("reference")
    fast, turn_fast, _ = _beside_wall("fast")
    swum_ref = np.linalg.norm(ref[-1, 10:12] - start)
    swum_fast = np.linalg.norm(fast[-1, 10:12] - start)
    assert abs(swum_fast - swum_ref) < 0.01 * swum_ref
    assert abs(turn_fast - turn_ref) < 0.06
    skin_ref, skin_fast = ref[:, 15:17], fast[:, 15:17]
    assert np.abs(skin_fast - skin_ref).max() < 0.1 * np.abs(skin_ref).max()
    assert abs(fast[0, 17] - ref[0, 17]) < 0.06 * abs(ref[0, 17])


def test_presets_are_named_and_resolved():
    fast = FlowParameters(resolution=16, stepping="fast")
    assert (fast.coupling_scheme, fast.step) == ("predicted", 5e-3)
    assert (FlowParameters(resolution=16).coupling_scheme, FlowParameters(resolution=16).step) == ("explicit", 1e-3)
    # explicit overrides win over the preset
    assert FlowParameters(resolution=16, stepping="fast", dt=1e-2).step == 1e-2
    with pytest.raises(ConfigError, match="stepping"):
        FlowParameters(stepping="quick")


def test_unknown_stepping_exits_2_naming_the_field(capsys):
    assert main(["swim", "--stepping", "quick", "--periods", "0.25", "--no-progress"]) == 2
    assert "stepping" in capsys.readouterr().err


def test_wall_study_keys_keep_reference_cases_and_separate_fast_ones():
    # a resumed reference study must find its existing files; a fast one must never reuse them
    assert Case(100.0, 1.0, 10.0, 16).key == "re100_dw1_p10_r16"
    assert Case(100.0, 1.0, 10.0, 16, stepping="fast").key == "re100_dw1_p10_r16_fast"


def test_decision_bench_reports_the_contract_fields(capsys):
    result = bench_decision(1.6, "fast", decisions=1, warmup=1)
    assert (result["stepping"], result["coupling"], result["dt"], result["grid"]) == ("fast", "predicted", 5e-3, 256)
    assert result["steps_per_decision"] == 100
    assert result["markers"] == result["bell_markers"] + 512  # the wall at h/2 across the 1.6 box
    assert result["decision_in_fft_pairs"] == pytest.approx(result["seconds_per_decision"] * 1e3 / result["fft_pair_ms"])
    assert main(["bench", "--decision", "--box", "2.4", "--json"]) == 2
    assert "box" in capsys.readouterr().err


def test_decision_bench_in_a_missions_scene(tmp_path, capsys):
    """bench --decision --mission builds the bell as the mission's run does: its box, grid and markers."""
    from jellymission.studies.bench import bench_decision_mission

    root = Path(__file__).resolve().parents[1] / "missions"
    result = bench_decision_mission(root / "external_flow.yaml", decisions=1, warmup=1)
    assert result["grid"] == [256, 256] and result["coupling"] == "predicted" and result["markers"] > 160
    assert result["seconds_per_decision"] > 0 and "against" not in result
    assert main(["bench", "--decision", "--mission", str(root / "cave_exploration_kinematic.yaml")]) == 2
    assert "kinematic" in capsys.readouterr().err
