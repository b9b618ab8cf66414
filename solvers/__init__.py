"""Immersed-boundary Navier-Stokes on a periodic MAC grid: FFT projection, Numba kernels.

Knows nothing of swimmers or missions; jellymission builds on it, never the other way.
"""

from numba.core import config as _numba_config

from .plans import cache_root as _cache_root

# Numba caches compiled kernels next to their sources by default, which for an installed package
# is site-packages. pip's uninstall does not know those files, and the solvers/__pycache__ left
# behind then shadows a later editable install as an empty namespace package (the README's
# `pip install .` followed by `pip install -e .` broke the console script that way). So the
# kernels are cached with the FFTW wisdom, unless NUMBA_CACHE_DIR says otherwise.
if not _numba_config.CACHE_DIR:
    _numba_config.CACHE_DIR = str(_cache_root() / "numba")

from .errors import BlowUpError, LeftBoxError, SolverInputError
from .flow import Fringe
from .grid import Grid
from .metrics import (
    divergence,
    kinetic_energy,
    lagrangian_force_torque,
    momentum,
    polygon_area,
    traction_force_torque,
    vorticity,
)
from .rigid import RigidBoundary
from .simulation import Fluid, Simulation
from .structure import ElasticBody, Loads

__all__ = [
    "BlowUpError",
    "ElasticBody",
    "Fluid",
    "Fringe",
    "Grid",
    "LeftBoxError",
    "Loads",
    "RigidBoundary",
    "Simulation",
    "SolverInputError",
    "divergence",
    "kinetic_energy",
    "lagrangian_force_torque",
    "momentum",
    "polygon_area",
    "traction_force_torque",
    "vorticity",
]
