"""``njit``: numba's nopython JIT with an on-disk cache, or a no-op without numba.

The small dense kernels of the engine (polytope cuts) are written as plain loops that
numba compiles; where numba is not installed they run as ordinary (slower) Python, so
the package works everywhere with one implementation.
"""
from __future__ import annotations

try:  # pragma: no cover - exercised by whichever environment runs the tests
    from numba import njit as _numba_njit

    HAVE_NUMBA = True

    def njit(fn):
        return _numba_njit(cache=True, nogil=True)(fn)

except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(fn):
        return fn
