"""Taylor-Green vortex: the exact decaying solution of Navier-Stokes on a periodic box."""

import numpy as np

from solvers import Fluid, Grid, Simulation, kinetic_energy

NU = 0.01
L = 2 * np.pi


def run_tgv(n: int, t_end: float = 1.0):
    grid = Grid(n, L)
    h = grid.h
    steps = int(np.ceil(t_end / (0.2 * h)))  # CFL 0.2 at |u| = 1
    sim = Simulation(grid, Fluid(1.0, NU), t_end / steps)
    xf, xc = grid.faces(), grid.centres()
    u0 = np.sin(xf)[:, None] * np.cos(xc)[None, :]
    v0 = -np.cos(xc)[:, None] * np.sin(xf)[None, :]
    sim.set_velocity(u0, v0, project=False)
    e0 = kinetic_energy(sim.u, sim.v, h)
    sim.run(steps)
    decay = np.exp(-2 * NU * sim.time)  # |k|^2 = 2 for the unit mode
    err = max(np.abs(sim.u - u0 * decay).max(), np.abs(sim.v - v0 * decay).max())
    return err, kinetic_energy(sim.u, sim.v, h) / (e0 * decay**2)


def test_velocity_converges_at_second_order_or_better():
    errors = [run_tgv(n)[0] for n in (32, 64, 128)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("TGV max velocity errors", errors, "orders", orders)
    # QUICK fluxes and AB2/CN give >= 2; 1.8 leaves room for the pre-asymptotic coarse grid
    assert np.all(orders >= 1.8), orders


def test_energy_follows_exact_decay_on_64():
    _, ratio = run_tgv(64)
    print(f"TGV 64^2 energy / exact = {ratio:.6f}")
    assert abs(ratio - 1.0) < 0.005
