"""A package's names loaded on first use (PEP 562), so that importing a light part of a package (its
settings, say) does not load torch, numba or the solver with the rest."""

from __future__ import annotations

import sys
from importlib import import_module


def lazy_names(package: str, where: dict[str, str]):
    """The module `__getattr__` for `package`: name -> the relative module that defines it, imported on first
    use and then kept as the package's own attribute."""

    def __getattr__(name: str):
        if name in where:
            value = getattr(import_module(where[name], package), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
