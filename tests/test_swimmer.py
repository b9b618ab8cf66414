"""The swimmer in the fluid: one decision's record, the sensors' sign conventions, the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from jellymission.swimmer import ROW_FIELDS, FlowParameters, Swimmer
from jellymission.swimmer.actions import Action
from solvers import SolverInputError

COARSE = FlowParameters(resolution=8)  # 128^2: a quarter period in well under a second


def test_one_decision_gives_a_full_record():
    swimmer = Swimmer(flow=COARSE, trace_every=0.025)  # periods: 10 samples a quarter
    record = swimmer.decide(Action.FORWARD)
    assert record.time == pytest.approx(0.5)
    assert record.quarter == 0 and record.action == record.chosen == 0
    assert record.key_points.shape == (3, 2)
    row = record.as_row()
    assert row.shape == (len(ROW_FIELDS),) and np.all(np.isfinite(row))
    assert len(swimmer.trace) == 10
    assert swimmer.quarter == 1


def test_lagrangian_sensor_is_minus_the_unbalanced_muscle_force():
    # springs and hinges cancel in the sum: what the fluid pushes back with is minus the loads
    swimmer = Swimmer(flow=COARSE)
    swimmer.decide(Action.RIGHT)
    swimmer.bell.set_forces(0.001, 0.003)
    body, loads, t = swimmer.bell.body, swimmer.bell.body.loads, 0.3
    body.compute_forces(t)  # springs, hinges and loads at the deformed shape
    direction = body.points[loads.to] - body.points[loads.frm]
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    applied = (loads.amplitude * loads.factor(t))[:, None] * direction
    lag, _ = swimmer.sense()
    assert lag[:2] == pytest.approx(-applied.sum(axis=0), rel=1e-6, abs=1e-12)


def test_self_propelled_bell_puts_no_net_force_or_torque_into_the_fluid():
    from jellymission.swimmer.bell import BellParameters
    from solvers import momentum

    swimmer = Swimmer(flow=COARSE, bell=BellParameters(self_propelled=True))
    towed = Swimmer(flow=COARSE)
    for s in (swimmer, towed):
        s.decide(Action.RIGHT)  # unequal loads: the paper's version has a net force and torque
        s.bell.body.compute_forces(0.3)  # at the shape the sensor sums over
    lag, _ = swimmer.sense()
    towed_lag, _ = towed.sense()
    assert np.abs(towed_lag).max() > 1e-3
    assert np.abs(lag).max() < 1e-12 * np.abs(towed_lag).max()
    p = momentum(swimmer.sim.u, swimmer.sim.v, swimmer.sim.grid.h)
    p_towed = momentum(towed.sim.u, towed.sim.v, towed.sim.grid.h)
    assert np.abs(p).max() < 1e-12 * np.abs(p_towed).max()  # the towed bell has pushed the box's fluid
    displacement = np.linalg.norm(swimmer.bell.points - Swimmer(flow=COARSE).bell.points, axis=1).max()
    assert displacement > 0.01 * 0.1  # the loads still move the markers (0.025 d0 after a quarter)


def test_regulation_turns_a_turn_into_a_glide():
    swimmer = Swimmer(flow=COARSE)
    swimmer.decide(Action.LEFT)
    second = swimmer.decide(Action.LEFT)
    assert second.chosen == Action.LEFT and second.action == Action.DRIFT
    free = Swimmer(flow=COARSE, regulation=False)
    free.decide(Action.LEFT)
    assert free.decide(Action.LEFT).action == Action.LEFT


def test_symmetric_forward_stroke_keeps_the_axis():
    swimmer = Swimmer(flow=COARSE)
    for _ in range(2):
        swimmer.decide(Action.FORWARD)
    assert abs(np.degrees(swimmer.bell.heading()) - 90.0) < 1e-6
    lag, skin = swimmer.sense()
    assert abs(lag[0]) < 1e-12 and abs(skin[0]) < 1e-8  # no sideways force on a symmetric bell


@pytest.mark.parametrize("kwargs, field", [({"reynolds": 0.0}, "reynolds"), ({"resolution": 12}, "resolution"),
                                           ({"dt": 0.3}, "dt"), ({"coupling": "semi"}, "coupling")])
def test_bad_flow_parameters_are_named(kwargs, field):
    with pytest.raises(SolverInputError, match=field):
        FlowParameters(**kwargs)


def test_cli_swim_json():
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "swim", "--action", "A0", "--periods", "0.5",
                        "--resolution", "8", "--json", "--no-progress"], capture_output=True, text=True, check=True)
    out = json.loads(p.stdout)
    for key in ("speed_d0_per_period", "heading_change_deg", "final_position", "seconds_per_period"):
        assert key in out
    assert out["applied_actions"] == [2, 0, 0, 0]
    assert out["coupling"] == "explicit" and out["dt"] == 1e-3  # the resolution's default, resolved


def test_cli_swim_blow_up_is_one_line_exit_1():
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "swim", "--resolution", "8", "--dt", "0.25",
                        "--no-progress"], capture_output=True, text=True)
    assert p.returncode == 1 and "blew up" in p.stderr and p.stderr.count("\n") == 1


def test_cli_swim_bad_action_exits_2():
    p = subprocess.run([sys.executable, "-m", "jellymission.cli", "swim", "--action", "A7"], capture_output=True, text=True)
    assert p.returncode == 2 and "action" in p.stderr and p.stderr.count("\n") == 1


def test_swimmer_overlapping_a_wall_is_refused():
    from jellymission.errors import ConfigError
    from solvers import RigidBoundary

    y = np.arange(0.0, 1.6, 0.005)
    wall = RigidBoundary("side wall", np.c_[np.full_like(y, 0.86), y])
    with pytest.raises(ConfigError, match="side wall"):
        Swimmer(centre=(0.8, 0.6), flow=COARSE, rigids=[wall])


def test_swimmer_checkpoint_resumes_bit_for_bit(tmp_path):
    from solvers import Simulation

    swimmer = Swimmer(flow=COARSE)
    swimmer.decide(Action.RIGHT)  # the pull-stroke loads, with their amplitudes, are part of the state
    path = swimmer.sim.save(tmp_path / "swim.npz")
    swimmer.sim.run(120)
    resumed = Simulation.load(path)
    resumed.run(120)
    assert np.array_equal(resumed.u, swimmer.sim.u)
    assert np.array_equal(resumed.bodies[0].points, swimmer.bell.points)
    assert resumed.bodies[0].loads.half_wave
