"""Implicit elastic coupling (solvers/coupling.py): stable past the explicit limit, and the same answer."""

import numpy as np
import pytest
from conftest import ellipse_ring, ring_body

from solvers import (
    BlowUpError,
    Fluid,
    Grid,
    Simulation,
    SolverInputError,
    momentum,
    polygon_area,
)

A, B = 0.25, 0.15


def bent_ring(grid: Grid, bending: float = 0.3):
    """An elliptical ring whose rest shape is the circle of the same area: bending drives it round."""
    ring = ring_body(ellipse_ring(A, B, (0.5, 0.5), grid.h / 2), stiffness=300.0, bending=bending)
    m = len(ring.points)
    ring.hinge_rest[:] = 2 * np.pi / m
    ring.spring_rest[:] = 2 * np.pi * np.sqrt(A * B) / m
    return ring


def radii(ring) -> np.ndarray:
    return np.linalg.norm(ring.points - ring.points.mean(axis=0), axis=1) / np.sqrt(A * B)


def test_implicit_coupling_holds_a_stiff_ring_that_explicit_loses():
    grid = Grid(64, 1.0)
    with pytest.raises(BlowUpError):  # explicit at dt = 2e-3 fails within some twenty steps
        Simulation(grid, Fluid(1.0, 0.02), 2e-3, [bent_ring(grid)]).run(100)
    reference = bent_ring(grid)
    Simulation(grid, Fluid(1.0, 0.02), 2.5e-4, [reference]).run(4000)  # explicit, 8x smaller step
    ring = bent_ring(grid)
    sim = Simulation(grid, Fluid(1.0, 0.02), 2e-3, [ring], coupling="implicit")
    area = polygon_area(ring.points)
    sim.run(500)
    print(f"t = 1: radius {radii(ring).min():.4f}..{radii(ring).max():.4f}, explicit "
          f"{radii(reference).min():.4f}..{radii(reference).max():.4f}")
    assert radii(ring).max() < 1.06  # well on its way from the ellipse (1.29) to the circle
    # the coupling is first order in dt: measured 0.2% from the explicit run at dt/8
    assert np.abs(radii(ring) - radii(reference)).max() < 0.005
    assert abs(polygon_area(ring.points) / area - 1) < 2e-3


def test_implicit_coupling_puts_no_net_force_into_the_fluid():
    grid = Grid(64, 1.0)
    ring = bent_ring(grid)
    sim = Simulation(grid, Fluid(1.0, 0.02), 2e-3, [ring], coupling="implicit")
    worst, peak = 0.0, 0.0
    for _ in range(10):
        sim.run(10)
        peak = max(peak, float(np.abs(sim.u).max()))
        worst = max(worst, float(np.abs(momentum(sim.u, sim.v, grid.h)).max()))
    assert peak > 1e-2
    assert worst < 1e-13 * peak * 64


def test_implicit_checkpoint_resumes_bit_for_bit(tmp_path):
    grid = Grid(64, 1.0)
    sim = Simulation(grid, Fluid(1.0, 0.02), 2e-3, [bent_ring(grid)], coupling="implicit")
    sim.run(20)
    path = sim.save(tmp_path / "ring.npz")
    sim.run(30)
    resumed = Simulation.load(path)
    assert resumed.coupling == "implicit"
    resumed.run(30)
    assert np.array_equal(resumed.u, sim.u)
    assert np.array_equal(resumed.bodies[0].points, sim.bodies[0].points)


def test_unknown_coupling_is_named():
    with pytest.raises(SolverInputError, match="coupling"):
        Simulation(Grid(16, 1.0), Fluid(1.0, 0.01), 1e-3, coupling="semi")
