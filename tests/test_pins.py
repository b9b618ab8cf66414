"""Results pinned bit for bit: a refactor of the loop, the controllers or the outputs must not move them.

The references in tests/data/pins/: the quickstart's trajectory and summary, the first 8 periods of
`jellymission evaluate mpc --first-seed 1004 --layouts 1` (the navigation suite's single_obstacle
instance 1004, a mission) and when it arrived, and two episodes of a small steered campaign. The fast
tests run the first periods of each; the slow ones run them whole. Float columns are compared exactly:
the same machine and the same code path must give the same bits. They were first made before the
episode loop was shared (commit eac5baa), and remade (`python tests/test_pins.py`) only for changes
meant to move them: the one-solve `fast` coupling, mpc's taut route, and the one evaluator (the
evaluation pin became the suite's run of the same layout: a mission's box, planner and watch).

The bits also depend on the FFT plans: FFTW_MEASURE may pick other algorithms on another machine, or
on this one once its wisdom cache is gone, and they round differently. So these tests plan from the
wisdom the pins were made with (tests/data/pins/fftw-wisdom.npz), never from the machine's cache.
"""

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pyfftw
import pytest

from jellymission.learning.campaign import Campaign, run_episode
from jellymission.mission import Mission
from jellymission.suites.evaluate import swim_instance
from jellymission.suites.schema import load_suite
from jellymission.suites.settings import NAVIGATION, Evaluation
from solvers import plans

PINS = Path(__file__).parent / "data" / "pins"
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def pinned_wisdom(tmp_path, monkeypatch):
    """Plan from the pins' wisdom alone; what planning adds is written to a copy, not to tests/data."""
    (tmp_path / "cache").mkdir()
    shutil.copy(PINS / "fftw-wisdom.npz", tmp_path / "cache" / "fftw-wisdom.npz")
    monkeypatch.setattr(plans, "cache_root", lambda: tmp_path / "cache")
    pyfftw.forget_wisdom()
    yield
    pyfftw.forget_wisdom()


def _trajectory(path: Path) -> list[dict]:
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _quickstart(tmp_path: Path, periods: float | None = None) -> tuple[dict, list[dict]]:
    mission = Mission.from_yaml(ROOT / "missions" / "quickstart.yaml")
    if periods is not None:
        mission = Mission(mission.spec.model_copy(update={"limits": mission.spec.limits.model_copy(
            update={"periods": periods})}), mission.base_dir)
    summary = mission.run(tmp_path / "out")
    return summary, _trajectory(tmp_path / "out" / "trajectory.csv")


def test_quickstart_first_periods_are_the_pinned_ones(tmp_path):
    _, rows = _quickstart(tmp_path, periods=3)
    reference = _trajectory(PINS / "quickstart_trajectory.csv")
    assert len(rows) == 13
    for k, row in enumerate(rows[:-1]):
        assert row == reference[k], f"trajectory.csv row {k} differs"
    # the last state: where the bell is, not the decision the period limit cut off
    for column in ("t_over_T", "x", "y", "heading_deg", "fx", "fy", "torque", "bell_wall_gap_d0"):
        assert rows[-1][column] == reference[12][column]


@pytest.mark.slow
def test_quickstart_is_the_pinned_run(tmp_path):
    summary, rows = _quickstart(tmp_path)
    assert rows == _trajectory(PINS / "quickstart_trajectory.csv")
    pinned = json.loads((PINS / "quickstart_summary.json").read_text())
    assert {k: summary[k] for k in pinned} == pinned


def _evaluation(periods: float) -> tuple[dict, np.ndarray]:
    """What `jellymission evaluate mpc --first-seed 1004 --layouts 1 --periods P` runs: (its record, the rows)."""
    suite = load_suite(ROOT / NAVIGATION)
    document = Evaluation(periods=periods).mission(suite, "single_obstacle", 1004)
    record, run = swim_instance(("mpc", "mpc", "single_obstacle", "test", 0, 1004, document, str(suite.base_dir), None))
    return record, np.array(run.log.rows)


def test_evaluation_first_periods_are_the_pinned_ones():
    record, rows = _evaluation(8.0)
    assert record["status"] == "period_limit"
    assert np.array_equal(rows, np.load(PINS / "evaluate_mpc_1004_rows.npy"))


@pytest.mark.slow
def test_evaluation_arrives_when_pinned():
    record, rows = _evaluation(50.0)
    arrival = json.loads((PINS / "evaluate_mpc_1004_end.json").read_text())
    assert {"status": record["status"], "t_over_T": record["t_over_T"]} == arrival
    assert np.array_equal(rows[:33], np.load(PINS / "evaluate_mpc_1004_rows.npy"))


def _campaign_rows(index: int) -> np.ndarray:
    campaign = Campaign(name="pin", seed=7, episodes=3, decisions=12, mix={"open": 1, "wall": 1, "cylinder": 1},
                        actions={"weights": [2, 1, 1, 1], "hold_periods": [1, 2], "steered": 0.5})
    return run_episode((campaign.model_dump(mode="json"), index))["rows"]


@pytest.mark.parametrize("index", [0, 2])
def test_campaign_episodes_are_the_pinned_ones(index):
    assert np.array_equal(_campaign_rows(index), np.load(PINS / f"campaign_pin_{index}.npy"))


def remake_pins(which: str = "all") -> None:
    """Write references anew from the code as it is (a change meant to move them; say so in its commit):
    `which` all, quickstart, evaluate or campaign. Planned from the pins' wisdom, so that a remade pin
    moves only where the code did; the wisdom file gains whatever new plans the runs made."""
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        shutil.copy(PINS / "fftw-wisdom.npz", Path(cache) / "fftw-wisdom.npz")
        plans.cache_root = lambda: Path(cache)
        pyfftw.forget_wisdom()
        if which in ("all", "quickstart"):
            with tempfile.TemporaryDirectory() as tmp:
                summary, _ = _quickstart(Path(tmp))
                shutil.copy(Path(tmp) / "out" / "trajectory.csv", PINS / "quickstart_trajectory.csv")
            keep = json.loads((PINS / "quickstart_summary.json").read_text())
            (PINS / "quickstart_summary.json").write_text(json.dumps({k: summary[k] for k in keep}, indent=1))
            print(f"quickstart {summary['status']} at {summary['t_over_T']} T")
        if which in ("all", "evaluate"):
            record, rows = _evaluation(50.0)
            np.save(PINS / "evaluate_mpc_1004_rows.npy", rows[:33])
            (PINS / "evaluate_mpc_1004_end.json").write_text(
                json.dumps({"status": record["status"], "t_over_T": record["t_over_T"]}))
            print(f"evaluate mpc 1004 {record['status']} at {record['t_over_T']} T")
        if which in ("all", "campaign"):
            for index in (0, 2):
                np.save(PINS / f"campaign_pin_{index}.npy", _campaign_rows(index))
        shutil.copy(plans.cache_file(), PINS / "fftw-wisdom.npz")  # the plans the new pins were made with


if __name__ == "__main__":
    import sys

    remake_pins(*sys.argv[1:2])
