"""numba's njit, with the compiled kernels cached beside the FFTW wisdom. Every kernel module imports njit
from here, so the cache folder is set before the first kernel is declared.

Numba caches compiled kernels next to their sources by default, which for an installed package is
site-packages. pip's uninstall does not know those files, and the solvers/__pycache__ left behind then
shadows a later editable install as an empty namespace package (the README's `pip install .` followed
by `pip install -e .` broke the console script that way). So the kernels are cached with the FFTW
wisdom, unless NUMBA_CACHE_DIR says otherwise."""

from numba import njit
from numba.core import config

from .plans import cache_root

if not config.CACHE_DIR:
    config.CACHE_DIR = str(cache_root() / "numba")

__all__ = ["njit"]
