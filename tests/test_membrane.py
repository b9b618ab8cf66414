"""A stretched elliptical membrane relaxes to the circle of the same area (incompressibility)."""

import numpy as np
from conftest import ellipse_ring, ring_body

from solvers import Fluid, Grid, Simulation, polygon_area

A, B = 0.25, 0.15


def test_ellipse_relaxes_to_circle_and_keeps_its_area():
    grid = Grid(128, 1.0)
    ring = ring_body(ellipse_ring(A, B, (0.5, 0.5), grid.h / 2), stiffness=300.0, rest_scale=1e-6)
    sim = Simulation(grid, Fluid(1.0, 0.02), 2e-4, [ring])
    area0 = polygon_area(ring.points)
    radius = np.sqrt(A * B)
    drift = []
    for _ in range(15):
        sim.run(500)
        drift.append(polygon_area(ring.points) / area0 - 1)
    r = np.linalg.norm(ring.points - ring.points.mean(axis=0), axis=1)
    print(f"radius {r.min():.5f}..{r.max():.5f} vs sqrt(ab) = {radius:.5f}; area drift {drift[-1]:+.3e}")
    assert np.all(np.abs(r / radius - 1) < 0.01)
    assert max(abs(d) for d in drift) < 0.005
