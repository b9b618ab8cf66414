"""pyfftw, imported without the interfaces it builds for the other FFT libraries it finds installed.

pyfftw's package import builds drop-in interfaces for scipy.fftpack, scipy.fft and dask.array whenever
those import; importing them is more than a second of every run's start on a shared two-core machine,
and the solver uses only FFTW objects and wisdom. So they are hidden for that one import (pyfftw skips an
interface whose library fails to import) and importable again after it."""

import sys


def _import_pyfftw():
    hidden = [name for name in ("dask", "scipy.fftpack") if name not in sys.modules]
    for name in hidden:
        sys.modules[name] = None  # an import of it raises ImportError
    try:
        import pyfftw
    finally:
        for name in hidden:
            if sys.modules.get(name, ...) is None:
                del sys.modules[name]
    return pyfftw


pyfftw = _import_pyfftw()

__all__ = ["pyfftw"]
