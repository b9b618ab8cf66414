"""Immersed-boundary Navier-Stokes on a periodic MAC grid: FFT projection, Numba kernels.

Knows nothing of swimmers or missions; jellymission builds on it, never the other way.
"""

from .errors import BlowUpError, SolverInputError
from .flow import Fringe
from .grid import Grid
from .metrics import (divergence, kinetic_energy, lagrangian_force_torque, momentum, polygon_area,
                      traction_force_torque, vorticity)
from .rigid import RigidBoundary
from .simulation import Fluid, Simulation
from .structure import ElasticBody, Loads

__all__ = [
    "BlowUpError", "ElasticBody", "Fluid", "Fringe", "Grid", "Loads", "RigidBoundary", "Simulation",
    "SolverInputError", "divergence", "kinetic_energy", "lagrangian_force_torque", "momentum",
    "polygon_area", "traction_force_torque", "vorticity",
]
