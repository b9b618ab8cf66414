import numpy as np
import pytest

from solvers import ElasticBody, Fluid, Grid, RigidBoundary, Simulation


def ellipse_ring(a: float, b: float, centre, spacing: float) -> np.ndarray:
    perimeter = np.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))
    m = int(np.ceil(perimeter / spacing))
    th = np.linspace(0, 2 * np.pi, m, endpoint=False)
    return np.c_[centre[0] + a * np.cos(th), centre[1] + b * np.sin(th)]


def ring_body(points: np.ndarray, stiffness: float, rest_scale: float = 1.0, bending: float = 0.0) -> ElasticBody:
    m = len(points)
    idx = np.arange(m)
    springs = np.c_[idx, (idx + 1) % m]
    hinges = np.c_[(idx - 1) % m, idx, (idx + 1) % m]
    rest, angle = ElasticBody.rest_state(points, springs, hinges)
    return ElasticBody("ring", points, springs, stiffness, rest * rest_scale, hinges, bending, angle)


@pytest.fixture
def scene():
    """A small scene with every kind of structure and a fringe: ring, rigid circle, wall."""
    from solvers import Fringe

    def make(n: int = 64, dt: float = 2e-3) -> Simulation:
        grid = Grid(n, 1.0)
        h = grid.h
        ring = ring_body(ellipse_ring(0.12, 0.08, (0.5, 0.5), h / 2), 50.0, 0.9, 1e-4)
        th = np.linspace(0, 2 * np.pi, int(np.pi * 0.1 / (h / 2)) + 1, endpoint=False)
        circle = RigidBoundary("circle", np.c_[0.2 + 0.05 * np.cos(th), 0.5 + 0.05 * np.sin(th)])
        wy = np.arange(0.0, 1.0, h / 2)
        wall = RigidBoundary("wall", np.c_[np.full_like(wy, 0.8), wy])
        fringe = Fringe(0.85, 1.0, (0.1, 0.0), rate=20.0)
        return Simulation(grid, Fluid(1.0, 0.01), dt, [ring], [circle, wall], fringe)

    return make
