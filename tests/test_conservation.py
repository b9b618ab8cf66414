"""Conservation and the discrete diagnostics: momentum with internal forces, divergence, vorticity, traction."""

import numpy as np
import pytest
from conftest import ellipse_ring, ring_body

from solvers import Fluid, Grid, Simulation, divergence, momentum, vorticity


def test_internal_forces_keep_momentum_zero():
    grid = Grid(64, 1.0)
    ring = ring_body(ellipse_ring(0.2, 0.1, (0.37, 0.52), grid.h / 2), stiffness=200.0, rest_scale=0.5, bending=1e-3)
    sim = Simulation(grid, Fluid(1.0, 0.01), 5e-4, [ring])
    peak = 0.0
    worst = 0.0
    for _ in range(20):
        sim.run(20)
        speed = float(np.abs(sim.u).max())
        peak = max(peak, speed)
        worst = max(worst, float(np.abs(momentum(sim.u, sim.v, grid.h)).max()))
    print(f"peak |u| {peak:.3e}, worst |total momentum| {worst:.3e}")
    assert peak > 1e-2  # the ring really drives the fluid
    assert worst < 1e-13 * peak * grid.length**2 * 64  # round-off on a 64^2 sum


def test_projection_leaves_discrete_divergence_at_round_off(scene):
    sim = scene()
    sim.run(30)
    div = divergence(sim.u, sim.v, sim.grid.h)
    assert np.abs(div).max() < 1e-10 * np.abs(sim.u).max() / sim.grid.h


def test_vorticity_of_a_shear_wave_is_exact_for_the_mac_difference():
    grid = Grid(32, 1.0)
    k = 2 * np.pi
    u = np.ones((32, 1)) * np.sin(k * grid.centres())[None, :]  # u(y) at the x-faces
    w = vorticity(u, np.zeros((32, 32)), grid.h)  # at the corners y = j h
    exact = -np.cos(k * grid.faces()) * np.sin(k * grid.h / 2) / (grid.h / 2)
    assert np.allclose(w, exact[None, :], atol=1e-12)


def test_traction_of_a_shear_flow_on_a_flat_face():
    # u = U sin(k y), p = 0: on a face with normal +y the traction is (mu du/dy, 0), on one with
    # normal +x it is (0, mu du/dy); bilinear sampling of the MAC differences is second order
    from solvers import traction_force_torque

    grid = Grid(64, 1.0)
    k, mu = 2 * np.pi, 0.01
    u = np.ones((64, 1)) * np.sin(k * grid.centres())[None, :]
    v = np.zeros((64, 64))
    p = np.zeros((64, 64))
    xs = np.linspace(0.2, 0.8, 41)
    pts = np.c_[xs, np.full_like(xs, 0.13)]
    lengths = np.full(len(xs), 0.6 / 41)
    up = np.tile([0.0, 1.0], (len(xs), 1))
    f, _ = traction_force_torque(u, v, p, grid.h, mu, pts, up, lengths, np.zeros(2))
    exact = mu * k * np.cos(k * 0.13) * 0.6
    assert f[0] == pytest.approx(exact, rel=2e-3) and abs(f[1]) < 1e-12
    side = np.tile([1.0, 0.0], (len(xs), 1))
    f, m = traction_force_torque(u, v, p, grid.h, mu, pts, side, lengths, np.zeros(2))
    assert f[1] == pytest.approx(exact, rel=2e-3) and abs(f[0]) < 1e-12
    assert m == pytest.approx(np.sum(xs * mu * k * np.cos(k * 0.13) * lengths), rel=2e-3)
