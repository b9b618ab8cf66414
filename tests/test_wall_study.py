"""The wall-study pipeline end to end on a coarse, short configuration: cases, resume, tables, plots."""

import csv
import json
import subprocess
import sys

import pytest

from jellymission.errors import ConfigError
from jellymission.studies.wall_study import run_study


def test_study_writes_every_figure_and_resumes(tmp_path):
    kwargs = dict(reynolds=[100.0], distances=[1.5], periods=0.5, resolution=8, workers=2)
    run_study(tmp_path, **kwargs)
    for name in ("fig2b_deflection", "fig6_signatures", "fig7_torque"):
        assert (tmp_path / f"{name}.csv").stat().st_size > 0
        assert (tmp_path / f"{name}.png").stat().st_size > 0
    with open(tmp_path / "fig7_torque.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["sensor"] for r in rows} == {"lagrangian", "pressure_skin"}
    assert all(abs(float(r["t_over_T"]) - 0.1) < 0.011 for r in rows)
    cases = sorted((tmp_path / "cases").iterdir())
    assert len(cases) == 2
    provenance = json.loads((tmp_path / "summary.json").read_text())["provenance"]
    assert provenance["flow"]["resolution"] == 8 and provenance["dt"] == 1e-3  # the study's grid, resolved
    stamps = [p.stat().st_mtime_ns for p in cases]
    run_study(tmp_path, **kwargs)  # everything is on disk: nothing is rerun
    assert [p.stat().st_mtime_ns for p in cases] == stamps


@pytest.mark.parametrize("kwargs, field", [({"distances": [0.5]}, "dw"), ({"reynolds": [0.0]}, "re")])
def test_bad_study_parameters_are_named(tmp_path, kwargs, field):
    with pytest.raises(ConfigError, match=field):
        run_study(tmp_path / "x", **{"periods": 1, "resolution": 8, **kwargs})
    assert not (tmp_path / "x").exists()


def test_cli_overlapping_wall_exits_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "wall-study", "--dw", "0.4", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "dw" in p.stderr


def test_study_runs_on_a_dask_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        run_study(tmp_path, reynolds=[100.0], distances=[2.0], periods=0.25, resolution=8,
                  cluster=cluster.scheduler_address)
    assert len(list((tmp_path / "cases").iterdir())) == 2
    assert (tmp_path / "fig2b_deflection.csv").exists()


def test_a_case_that_blows_up_names_itself_and_keeps_nothing_half_written(tmp_path):
    # the error crosses the process pool intact (BlowUpError pickles with its step and time)
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "wall-study", "--re", "100", "--dw", "2",
                        "--resolution", "8", "--dt", "0.25", "--out", str(tmp_path), "--no-progress", "--workers", "1"],
                       capture_output=True, text=True)
    assert p.returncode == 1 and p.stderr.count("\n") == 1
    assert "case re100_" in p.stderr and "blew up" in p.stderr
    assert not list((tmp_path / "cases").iterdir()) and not (tmp_path / "summary.json").exists()
