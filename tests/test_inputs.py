"""Bad solver input is refused at the door with a message naming the field."""

import json
import subprocess
import sys

import numpy as np
import pytest

from solvers import (
    ElasticBody,
    Fluid,
    Fringe,
    Grid,
    RigidBoundary,
    Simulation,
    SolverInputError,
)


@pytest.mark.parametrize("n", [88, 0, 7])
def test_grid_count_must_be_fft_friendly(n):
    with pytest.raises(SolverInputError, match="grid.n"):
        Grid(n, 1.0)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan")])
def test_dt_must_be_positive(dt):
    with pytest.raises(SolverInputError, match="dt"):
        Simulation(Grid(16, 1.0), Fluid(1.0, 0.01), dt)


def test_zero_viscosity_is_refused():
    with pytest.raises(SolverInputError, match="fluid.mu"):
        Fluid(1.0, 0.0)


def test_marker_outside_box_is_named():
    wall = RigidBoundary("wall", np.array([[0.5, 0.5], [1.2, 0.5]]))
    with pytest.raises(SolverInputError, match=r"'wall'.*marker 1 at \(1.2, 0.5\).*outside"):
        Simulation(Grid(16, 1.0), Fluid(1.0, 0.01), 1e-3, rigids=[wall])


def test_bad_spring_index_is_named():
    with pytest.raises(SolverInputError, match="springs"):
        ElasticBody("bell", np.zeros((3, 2)) + 0.5, [[0, 3]], 1.0, 1.0)


def test_fringe_too_strong_is_refused():
    with pytest.raises(SolverInputError, match="fringe.rate"):
        Simulation(Grid(16, 1.0), Fluid(1.0, 0.01), 1e-2, fringe=Fringe(0.1, 0.3, (1.0, 0.0), rate=500.0))


def test_cli_bad_grid_exits_2_with_one_line():
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "bench", "--grid", "88"],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip().count("\n") == 0 and "grid.n" in p.stderr


def test_cli_bench_json_fields():
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "bench", "--grid", "64", "--steps", "5", "--json"],
                       capture_output=True, text=True, check=True)
    out = json.loads(p.stdout)
    for key in ("grid", "ns_per_cell_step", "fft_pair_ms", "step_ms", "ratio_step_to_fft_pair", "seconds_per_period"):
        assert key in out
    assert out["grid"] == 64 and out["step_ms"] > 0
    assert out["seconds_per_period"] == pytest.approx(out["step_ms"] * 2.0, rel=1e-9)


@pytest.mark.parametrize("mission", ["quickstart.yaml", "cave_exploration.yaml", "cave_team.yaml"])
def test_the_estimates_terms_are_what_bench_measures(mission):
    """validate's CPU-time model takes the cells, markers and steps per decision that `bench --decision
    --mission` reports for the swimmer the run builds (not a timing: the inputs must be the same)."""
    from pathlib import Path

    from jellymission.mission import Mission
    from jellymission.studies.bench import estimate_cpu_seconds, mission_cost_terms, mission_swimmer

    path = Path(__file__).resolve().parents[1] / "missions" / mission
    terms = mission_cost_terms(Mission.from_yaml(path).validate().scene)
    swimmer, _ = mission_swimmer(path)
    grid = swimmer.sim.grid
    assert terms == {"grid": [grid.nx, grid.ny], "cells": grid.nx * grid.ny,
                     "markers": sum(len(b.points) for b in swimmer.bells) + sum(len(w.points) for w in swimmer.sim.rigids),
                     "steps_per_decision": swimmer.steps_per_quarter, "bells": len(swimmer.bells)}
    # seconds grow with every term, and a kinematic preview (no cells) costs start-up and planning only
    base = estimate_cpu_seconds(terms["cells"], terms["markers"], terms["steps_per_decision"], 10)
    assert base < estimate_cpu_seconds(terms["cells"] * 2, terms["markers"], terms["steps_per_decision"], 10)
    assert base < estimate_cpu_seconds(terms["cells"], terms["markers"] * 2, terms["steps_per_decision"], 10)
    assert base < estimate_cpu_seconds(terms["cells"], terms["markers"], terms["steps_per_decision"], 20)
    assert 0 < estimate_cpu_seconds(0, 0, 0, 10) < base
