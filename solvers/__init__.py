"""Immersed-boundary Navier-Stokes on a periodic MAC grid: FFT projection, Numba kernels.

Knows nothing of swimmers or missions; jellymission builds on it, never the other way. The names below
load their modules on first use: importing the package (for its errors, say) loads neither numba nor
FFTW."""

from importlib import import_module

_WHERE = {"BlowUpError": ".errors", "LeftBoxError": ".errors", "SolverInputError": ".errors", "Fringe": ".flow",
          "Grid": ".grid", "divergence": ".metrics", "kinetic_energy": ".metrics",
          "lagrangian_force_torque": ".metrics", "momentum": ".metrics", "polygon_area": ".metrics",
          "traction_force_torque": ".metrics", "vorticity": ".metrics", "RigidBoundary": ".rigid",
          "Fluid": ".simulation", "Simulation": ".simulation", "ElasticBody": ".structure", "Loads": ".structure"}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = globals()[name] = getattr(import_module(_WHERE[name], __name__), name)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
