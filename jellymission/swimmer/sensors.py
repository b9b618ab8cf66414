"""The two hydrodynamic force sensors of the swimmer; both return (Fx, Fy, M) acting ON the swimmer,
with M counter-clockwise positive about the given centre.

lagrangian     the authors' definition: minus the sum of the bell's Lagrangian forces. For a
               massless body springs and hinges cancel in the sum, so this is what the
               muscle loads leave unbalanced; it sees the fluid only through the bell's shape.
pressure_skin  the traction (pressure and viscous stress) on the outer, exumbrellar face
               only, sampled 2.5 h outside the membrane (beyond the 2h kernel support),
               like a skin of pressure sensors. Pressure is gauge: zero box mean.
"""

from __future__ import annotations

import numpy as np

from solvers import Simulation, lagrangian_force_torque, traction_force_torque

from ..errors import ConfigError
from .bell import Bell

SENSORS = ("lagrangian", "pressure_skin")
SKIN_OFFSET_CELLS = 2.5


def lagrangian(bell: Bell, centre: np.ndarray) -> np.ndarray:
    f, m = lagrangian_force_torque(bell.points, bell.body.forces, centre)
    return np.array([f[0], f[1], m])


def pressure_skin(sim: Simulation, bell: Bell, centre: np.ndarray) -> np.ndarray:
    points, normals, lengths = bell.outer_face(SKIN_OFFSET_CELLS * sim.grid.h)
    f, m = traction_force_torque(sim.u, sim.v, sim.pressure(), sim.grid.h, sim.fluid.mu, points, normals, lengths, centre)
    return np.array([f[0], f[1], m])


def check_name(name: str) -> str:
    if name not in SENSORS:
        raise ConfigError(f"sensor: must be one of {', '.join(SENSORS)}, got {name!r}")
    return name
