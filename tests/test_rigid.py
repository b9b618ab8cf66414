"""Rigid immersed boundaries: no fluid passes a wall, and a moving wall drags fluid without slip."""

import numpy as np

from solvers import Fluid, Fringe, Grid, RigidBoundary, Simulation
from solvers.delta import interpolate


def full_span_wall(grid: Grid, x: float, velocity=(0.0, 0.0), name="wall") -> RigidBoundary:
    y = np.arange(0.0, grid.length, grid.h / 2)
    return RigidBoundary(name, np.c_[np.full_like(y, x), y], velocity)


def test_wall_holds_a_pressure_load_without_leaking():
    # A fringe strip drives the fluid at U = 1 towards a wall spanning the periodic box. Any flux
    # through the wall would show as a mean x-velocity, since div u = 0 makes the flux through
    # every cross-section equal.
    grid = Grid(64, 1.0)
    wall = full_span_wall(grid, 0.6)
    sim = Simulation(grid, Fluid(1.0, 0.01), 2e-3, [], [wall], Fringe(0.1, 0.4, (1.0, 0.0), rate=20.0))
    sim.run(1000)
    leak = float(sim.u.mean())
    load = -wall.forces[:, 0].sum()
    slip = np.empty_like(wall.points)
    interpolate(sim.u, sim.v, wall.points, grid.h, slip)
    print(f"net flux / (U L) = {leak:.2e}, max normal velocity on the wall {np.abs(slip[:, 0]).max():.2e}, load {load:.3f}")
    assert load > 1.0  # the wall really holds the driven fluid back
    assert abs(leak) < 1e-3
    assert np.abs(slip[:, 0]).max() < 1e-3


def test_moving_wall_gives_couette_profile():
    # Two horizontal walls, one moving at U: between them (and across the periodic seam) the
    # steady velocity is linear in y; no slip at both walls.
    grid = Grid(64, 1.0)
    x = np.arange(0.0, 1.0, grid.h / 2)
    lower = RigidBoundary("lower", np.c_[x, np.full_like(x, 0.25)])
    upper = RigidBoundary("upper", np.c_[x, np.full_like(x, 0.75)], (1.0, 0.0))
    sim = Simulation(grid, Fluid(1.0, 0.05), 2e-3, [], [lower, upper])
    sim.run(3000)  # 6 time units, several diffusion times (0.5^2 / 0.05 = 5)
    y = grid.centres()
    profile = sim.u.mean(axis=0)
    inside = (y > 0.25 + 3 * grid.h) & (y < 0.75 - 3 * grid.h)  # outside the kernel's reach
    exact = (y[inside] - 0.25) / 0.5
    slip = np.empty_like(upper.points)
    interpolate(sim.u, sim.v, upper.points, grid.h, slip)
    error = np.abs(profile[inside] - exact).max()
    print(f"max Couette error {error:.3e} (h/H = {grid.h / 0.5:.3e}), moving-wall slip {np.abs(slip[:, 0] - 1).max():.2e}")
    # the regularised delta smears each wall over ~2h: an O(h) shift of the effective wall
    assert error < 1.5 * grid.h / 0.5
    assert np.abs(slip[:, 0] - 1.0).max() < 0.01


def test_boundaries_sharing_fluid_stay_stable():
    # Two walls on top of each other: each alone would push the full correction, together
    # twice it, unless the gain is normalised over all rigid markers at once.
    grid = Grid(64, 1.0)
    walls = [full_span_wall(grid, 0.6, name="a"), full_span_wall(grid, 0.6 + grid.h / 3, name="b")]
    sim = Simulation(grid, Fluid(1.0, 0.01), 2e-3, [], walls, Fringe(0.1, 0.4, (1.0, 0.0), rate=20.0))
    sim.run(500)
    assert abs(float(sim.u.mean())) < 1e-3
    assert np.isfinite(sim.u).all() and np.abs(sim.u).max() < 2.0
