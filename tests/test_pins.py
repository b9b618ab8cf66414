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

And they depend on the machine: the processor's vector units (Numba compiles for the host, so the
width of a vectorised sum and the use of fused multiply-adds change the last bits) and the versions of
numpy, scipy, Numba and FFTW. Pins made on an Intel machine differ from an AMD EPYC's by 1e-13
relative after one period. So the pins record the machine they were made on (machine.json): there
the comparison is exact; elsewhere it is to 1e-9 relative (1e-12 absolute), ten thousand times what
two machines part by over these few periods and far below what any change of the code moves, and the
decisions (actions, quarters, statuses) must still be the same.
"""

import csv
import json
import platform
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
RTOL, ATOL = 1e-9, 1e-12  # on another machine than the pins' (module docstring)


def machine() -> dict:
    """What the bits depend on besides the code: the processor and its vector units, the numeric libraries."""
    import llvmlite
    import numba
    import scipy

    cpu, flags = platform.processor(), []
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                cpu = value.strip()
            elif key.strip() == "flags":
                flags = value.split()
                break
    except OSError:
        pass
    return {"cpu": cpu, "vector_units": sorted(f for f in flags if f.startswith(("sse", "avx", "fma"))),
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "numba": numba.__version__, "llvmlite": llvmlite.__version__, "pyfftw": pyfftw.__version__}


def _pins_machine() -> bool:
    made_on = PINS / "machine.json"
    return made_on.exists() and json.loads(made_on.read_text()) == machine()


EXACT = _pins_machine()


def _same(actual, reference) -> bool:
    """Equal to the bit on the pins' machine; elsewhere numbers to RTOL/ATOL and everything else equal."""
    if EXACT:
        return actual == reference if not isinstance(actual, np.ndarray) else np.array_equal(actual, reference)
    if isinstance(actual, np.ndarray):
        return actual.shape == reference.shape and np.allclose(actual, reference, rtol=RTOL, atol=ATOL)
    if isinstance(actual, dict):
        return actual.keys() == reference.keys() and all(_same(actual[k], reference[k]) for k in actual)
    if isinstance(actual, (list, tuple)):
        return len(actual) == len(reference) and all(_same(a, b) for a, b in zip(actual, reference))
    numbers = [_number(actual), _number(reference)]
    if None not in numbers and isinstance(numbers[0], float):
        return bool(np.isclose(*numbers, rtol=RTOL, atol=ATOL))
    return actual == reference


def _number(value):
    """A float as it stands or as a CSV cell writes it; None for anything else (integers compare exactly)."""
    if isinstance(value, float):
        return value
    if isinstance(value, str) and any(c in value for c in ".eE") and not value.isalpha():
        try:
            return float(value)
        except ValueError:
            return None
    return None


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
        assert _same(row, reference[k]), f"trajectory.csv row {k} differs"
    # the last state: where the bell is, not the decision the period limit cut off
    for column in ("t_over_T", "x", "y", "heading_deg", "fx", "fy", "torque", "bell_wall_gap_d0"):
        assert _same(rows[-1][column], reference[12][column]), column


@pytest.mark.slow
def test_quickstart_is_the_pinned_run(tmp_path):
    summary, rows = _quickstart(tmp_path)
    assert _same(rows, _trajectory(PINS / "quickstart_trajectory.csv"))
    pinned = json.loads((PINS / "quickstart_summary.json").read_text())
    assert _same({k: summary[k] for k in pinned}, pinned)


def _evaluation(periods: float) -> tuple[dict, np.ndarray]:
    """What `jellymission evaluate mpc --first-seed 1004 --layouts 1 --periods P` runs: (its record, the rows)."""
    suite = load_suite(ROOT / NAVIGATION)
    document = Evaluation(periods=periods).mission(suite, "single_obstacle", 1004)
    record, run = swim_instance(("mpc", "mpc", "single_obstacle", "test", 0, 1004, 0, document, str(suite.base_dir), None))
    return record, np.array(run.log.rows)


def test_evaluation_first_periods_are_the_pinned_ones():
    record, rows = _evaluation(8.0)
    assert record["status"] == "period_limit"
    assert _same(rows, np.load(PINS / "evaluate_mpc_1004_rows.npy"))


@pytest.mark.slow
def test_evaluation_arrives_when_pinned():
    record, rows = _evaluation(50.0)
    arrival = json.loads((PINS / "evaluate_mpc_1004_end.json").read_text())
    assert {"status": record["status"], "t_over_T": record["t_over_T"]} == arrival
    assert _same(rows[:33], np.load(PINS / "evaluate_mpc_1004_rows.npy"))


def _campaign_rows(index: int) -> np.ndarray:
    campaign = Campaign(name="pin", seed=7, episodes=3, decisions=12, mix={"open": 1, "wall": 1, "cylinder": 1},
                        actions={"weights": [2, 1, 1, 1], "hold_periods": [1, 2], "steered": 0.5})
    return run_episode((campaign.model_dump(mode="json"), index))["rows"]


@pytest.mark.parametrize("index", [0, 2])
def test_campaign_episodes_are_the_pinned_ones(index):
    assert _same(_campaign_rows(index), np.load(PINS / f"campaign_pin_{index}.npy"))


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
        (PINS / "machine.json").write_text(json.dumps(machine(), indent=1))  # and the machine


if __name__ == "__main__":
    import sys

    remake_pins(*sys.argv[1:2])
