"""Checkpoint and resume continue bit for bit; a run that blows up stops with a clear error."""

import numpy as np
import pytest

from solvers import BlowUpError, Fluid, Grid, Simulation


def test_resume_is_bit_for_bit(scene, tmp_path):
    reference = scene()
    reference.run(40)
    path = reference.save(tmp_path / "state.npz")
    reference.run(40)

    resumed = Simulation.load(path)
    assert resumed.step_index == 40
    resumed.run(40)
    assert resumed.time == reference.time
    assert np.array_equal(resumed.u, reference.u) and np.array_equal(resumed.v, reference.v)
    for a, b in zip(reference.structures, resumed.structures):
        assert np.array_equal(a.points, b.points), a.name
        assert np.array_equal(a.forces, b.forces), a.name
    assert np.array_equal(resumed.pressure(), reference.pressure())


def _twin(sim: Simulation, **changes) -> Simulation:
    """The same scene (structures copied) with other solver settings."""
    import copy

    return Simulation(sim.grid, sim.fluid, sim.dt, copy.deepcopy(sim.bodies), copy.deepcopy(sim.rigids), sim.fringe,
                      **changes)


def test_estimated_plans_repeat_without_wisdom_and_resume_bit_for_bit(scene, tmp_path):
    import pyfftw

    base = scene()
    u0, v0 = base.u.copy(), base.v.copy()
    first = _twin(base, fft_effort="estimate")
    first.set_velocity(u0, v0, project=False)
    first.run(20)
    path = first.save(tmp_path / "state.npz")
    first.run(20)
    pyfftw.forget_wisdom()  # a fresh process on another machine holds no wisdom: the estimate needs none
    second = _twin(base, fft_effort="estimate")
    second.set_velocity(u0, v0, project=False)
    second.run(40)
    resumed = Simulation.load(path)
    resumed.run(20)
    for other in (second, resumed):
        assert other.fft_effort == "estimate"
        assert np.array_equal(other.u, first.u) and np.array_equal(other.v, first.v)
        assert np.array_equal(other.bodies[0].points, first.bodies[0].points)


def test_checkpoint_is_written_atomically(scene, tmp_path):
    sim = scene()
    sim.run(2)
    sim.save(tmp_path / "state.npz")
    assert [p.name for p in tmp_path.iterdir()] == ["state.npz"]


def test_unreadable_checkpoint_is_named(tmp_path):
    bad = tmp_path / "junk.npz"
    bad.write_text("not a checkpoint")
    with pytest.raises(ValueError, match="junk.npz"):
        Simulation.load(bad)


def test_cfl_violation_stops_with_step_and_time():
    grid = Grid(32, 1.0)
    sim = Simulation(grid, Fluid(1.0, 1e-3), dt=0.05)  # |u| = 1 gives CFL = 1.6
    shear = np.sin(2 * np.pi * grid.centres())  # u(y): divergence free, survives the projection
    sim.set_velocity(np.ones((32, 1)) * shear[None, :], np.zeros((32, 32)))
    with pytest.raises(BlowUpError, match=r"CFL = 1.59 > 1 at step 0 \(t = 0, ") as info:
        sim.step()
    assert info.value.step == 0


def test_stiff_membrane_blows_up_with_clear_error(scene):
    from conftest import ellipse_ring, ring_body

    grid = Grid(32, 1.0)
    ring = ring_body(ellipse_ring(0.2, 0.1, (0.5, 0.5), grid.h / 2), stiffness=1e7, rest_scale=0.5)
    sim = Simulation(grid, Fluid(1.0, 0.01), 1e-2, [ring])
    with pytest.raises(BlowUpError, match=r"blew up.*step \d+ \(t = "):
        sim.run(200)
