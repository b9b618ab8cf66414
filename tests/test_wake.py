"""The wake study end to end on a coarse, short configuration: cases, resume, wake.json, wake.png, and the
bells feeling each other when close and hardly when far."""

import json
import subprocess
import sys

import pytest

from jellymission.errors import ConfigError
from jellymission.studies.wake import run_study

# d0/8, 2 periods from rest, late speed over period 2 against the bell alone's (0.185 d0/T), measured:
#   side by side 1.5 d0: 0.73 each; 6 d0: 0.987 each. In line 1.5 d0: leader 1.42, follower's distance 0.93.
KWARGS = dict(spacings=[1.5, 6.0], periods=2, resolution=8, workers=1)


def _bell(summary, layout, spacing, role):
    case = next(c for c in summary["cases"] if c["layout"] == layout and c["spacing_d0"] == spacing)
    return next(b for b in case["bells"] if b["role"] == role)


def test_two_bells_feel_each_other_close_and_hardly_far(tmp_path):
    summary = run_study(tmp_path, **KWARGS)
    assert (tmp_path / "wake.png").stat().st_size > 0
    assert json.loads((tmp_path / "wake.json").read_text()) == summary
    assert len(summary["cases"]) == 5 and len(list((tmp_path / "cases").glob("*.json"))) == 5
    assert summary["alone"]["late_speed_d0_per_period"] > 0.1
    assert _bell(summary, "alone", None, "alone")["late_speed_ratio"] == 1.0

    leader, follower = (_bell(summary, "in_line", 1.5, r) for r in ("leader", "follower"))
    assert leader["late_speed_ratio"] > 1.3
    assert abs(follower["distance_ratio"] - 1) > 0.05
    left, right = (_bell(summary, "side_by_side", 1.5, r) for r in ("left", "right"))
    assert left["late_speed_ratio"] < 0.8
    # mirror images: the left bell turns counter-clockwise as much as the right one turns clockwise
    assert left["heading_change_deg"] > 1 and right["heading_change_deg"] == pytest.approx(-left["heading_change_deg"])
    for role in ("left", "right"):
        assert _bell(summary, "side_by_side", 6.0, role)["late_speed_ratio"] == pytest.approx(1, abs=0.03)
    assert all(c["min_edge_gap_d0"] > 1 for c in summary["cases"])

    stamps = [p.stat().st_mtime_ns for p in sorted((tmp_path / "cases").glob("*.json"))]
    assert run_study(tmp_path, **KWARGS) == summary  # everything is on disk: nothing is rerun
    assert [p.stat().st_mtime_ns for p in sorted((tmp_path / "cases").glob("*.json"))] == stamps


@pytest.mark.parametrize("kwargs, says", [({"spacings": [1.0]}, "contact distance"),
                                          ({"spacings": [4.0], "periods": 30}, "does not fit"),
                                          ({"periods": 0}, "periods")])
def test_bad_study_parameters_are_named_and_nothing_is_written(tmp_path, kwargs, says):
    with pytest.raises(ConfigError, match=says):
        run_study(tmp_path / "x", **{**KWARGS, **kwargs})
    assert not (tmp_path / "x").exists()


def test_cli_bad_spacing_exits_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "wake-study", "--spacings", "0.9", "--resolution", "8",
                        "--out", str(tmp_path / "o"), "--no-progress"], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.startswith("error: spacings:") and p.stderr.count("\n") == 1
    assert not (tmp_path / "o").exists()
