"""The wall-study pipeline end to end on a coarse, short configuration: cases, resume, tables, plots."""

import csv
import json
import os
import subprocess
import sys

import pytest

from jellymission.errors import ConfigError
from jellymission.rundir import FolderBusy, hold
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
    cases = sorted((tmp_path / "cases").glob("*.json"))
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
    assert len(list((tmp_path / "cases").glob("*.json"))) == 2
    assert (tmp_path / "fig2b_deflection.csv").exists()


def test_a_case_that_blows_up_names_itself_and_keeps_nothing_half_written(tmp_path):
    # the error crosses the process pool intact (BlowUpError pickles with its step and time)
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "wall-study", "--re", "100", "--dw", "2",
                        "--resolution", "8", "--dt", "0.25", "--out", str(tmp_path), "--no-progress", "--workers", "1"],
                       capture_output=True, text=True)
    assert p.returncode == 1 and p.stderr.count("\n") == 1
    assert "case re100_" in p.stderr and "blew up" in p.stderr
    assert not list((tmp_path / "cases").iterdir()) and not (tmp_path / "summary.json").exists()


def test_a_damaged_case_is_run_again_and_the_figures_do_not_change(tmp_path, capsys):
    kwargs = dict(reynolds=[100.0], distances=[2.0], periods=0.25, resolution=8, workers=1)
    run_study(tmp_path, **kwargs)
    figures = {p.name: p.read_bytes() for p in tmp_path.glob("*.csv")}
    damaged, kept = sorted((tmp_path / "cases").glob("*.json"))
    good, stamp = damaged.read_bytes(), kept.stat().st_mtime_ns
    data = bytearray(good)
    data[len(data) // 2] ^= 0x01  # one digit of the trace changes: still valid JSON, no longer the result
    damaged.write_bytes(bytes(data))
    capsys.readouterr()
    run_study(tmp_path, **kwargs)
    assert damaged.read_bytes() == good and kept.stat().st_mtime_ns == stamp
    assert capsys.readouterr().err.count(f"{damaged} is damaged") == 1
    assert {p.name: p.read_bytes() for p in tmp_path.glob("*.csv")} == figures


def test_a_study_folder_in_use_is_refused_before_any_work(tmp_path):
    with hold(tmp_path, "another study"), pytest.raises(FolderBusy, match=f"pid {os.getpid()}"):
        run_study(tmp_path, reynolds=[100.0], distances=[2.0], periods=0.25, resolution=8, workers=1)
    assert not (tmp_path / "cases").exists()


def test_cli_out_that_is_a_file_exits_2_in_one_line(tmp_path):
    (tmp_path / "f").write_text("keep")
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "wall-study", "--out", str(tmp_path / "f"),
                        "--no-progress"], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr == f"error: --out {tmp_path / 'f'}: exists and is not a folder\n"
    assert (tmp_path / "f").read_text() == "keep"
