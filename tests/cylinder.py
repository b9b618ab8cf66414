"""Flow past a fixed cylinder at Re = 100: Strouhal number, mean drag, boundary slip.

The cylinder (diameter D = 1, free stream U = 1, nu = 1/Re) sits a quarter of the way along a
periodic box of side `box` D; a fringe strip over the last 2.5 D restores the free stream
before the wake re-enters. Blockage is D / box. Forces come two ways: the sum of the rigid
markers' Lagrangian forces, and the traction integrated on a circle 3h outside the surface
(outside the kernel support), which also checks the pressure and stress sampling.

    python tests/cylinder.py [--n 512] [--box 16] [--box-y 8] [--t-end 120]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from solvers import (
    Fluid,
    Fringe,
    Grid,
    RigidBoundary,
    Simulation,
    traction_force_torque,
)
from solvers.delta import interpolate


def run_cylinder(n: int = 512, box: float = 16.0, t_end: float = 120.0, re: float = 100.0, cfl: float = 0.25,
                 box_y: float | None = None) -> dict:
    """`box_y` (in D, default `box`) makes the box a rectangle box x box_y with the same cells."""
    ny = n if box_y is None else int(round(n * box_y / box))
    grid = Grid(n, box, ny)
    h = grid.h
    dt = cfl * h
    box_y = grid.ly
    centre = np.array([box / 4, box_y / 2])
    m = int(np.ceil(np.pi / (h / 2)))
    th = np.linspace(0, 2 * np.pi, m, endpoint=False)
    ring = np.c_[np.cos(th), np.sin(th)]
    cylinder = RigidBoundary("cylinder", centre + 0.5 * ring)
    fringe = Fringe(box - 2.5, box, (1.0, 0.0), rate=min(4.0, 0.9 / dt))
    sim = Simulation(grid, Fluid(1.0, 1.0 / re), dt, [], [cylinder], fringe)
    # a small antisymmetric kick so shedding starts within a few periods
    v0 = 0.01 * np.sin(2 * np.pi * grid.centres(0) / box)[:, None] * np.ones(ny)
    sim.set_velocity(np.ones((n, ny)), v0)

    skin_radius = 0.5 + 3 * h
    skin = centre + skin_radius * ring
    skin_len = np.full(m, 2 * np.pi * skin_radius / m)
    steps = int(round(t_end / dt))
    t_avg = t_end / 2
    times, drag, lift, skin_drag = [], [], [], []

    def record(s: Simulation) -> None:
        force = -cylinder.forces.sum(axis=0)
        times.append(s.time)
        drag.append(2 * force[0])
        lift.append(2 * force[1])
        if s.time >= t_avg and len(times) % 20 == 0:
            f, _ = traction_force_torque(s.u, s.v, s.pressure(), h, s.fluid.mu, skin, ring, skin_len, centre)
            skin_drag.append(2 * f[0])

    t0 = time.perf_counter()
    sim.run(steps, record)
    wall = time.perf_counter() - t0
    times, drag, lift = map(np.asarray, (times, drag, lift))
    late = times >= t_avg
    cl = lift[late] - lift[late].mean()
    up = times[late][1:][(cl[:-1] < 0) & (cl[1:] >= 0)]
    slip = np.empty_like(cylinder.points)
    interpolate(sim.u, sim.v, cylinder.points, h, slip)
    return {
        "n": n if ny == n else [n, ny], "box_D": box if ny == n else [box, box_y], "blockage": 1.0 / box_y, "D_over_h": 1.0 / h, "dt": dt, "steps": steps,
        "strouhal": float(1.0 / np.mean(np.diff(up))) if len(up) > 2 else float("nan"),
        "shedding_periods_averaged": int(max(len(up) - 1, 0)),
        "mean_drag_coefficient": float(drag[late].mean()),
        "lift_amplitude": float(np.abs(cl).max()),
        "traction_mean_drag_coefficient": float(np.mean(skin_drag)),
        "max_boundary_slip_over_U": float(np.abs(slip).max()),
        "wall_seconds": wall,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=512)
    p.add_argument("--box", type=float, default=16.0, help="box side in diameters")
    p.add_argument("--box-y", type=float, default=None, help="box height in diameters (default: --box)")
    p.add_argument("--t-end", type=float, default=120.0, help="time in D/U; the second half is averaged")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    r = run_cylinder(a.n, a.box, a.t_end, box_y=a.box_y)
    if a.json:
        print(json.dumps(r))
    else:
        for k, v in r.items():
            print(f"{k:>32}: {v:.4g}" if isinstance(v, float) else f"{k:>32}: {v}")


if __name__ == "__main__":
    main()
