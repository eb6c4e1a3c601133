"""Coordinates by name or index, and angle differences: one home for each (engine level).

* :func:`index_of` / :func:`indices_of`: a coordinate's index from its name or index, with the
  error that names what was being read and the known names (never a bare ``ValueError``);
* :func:`wrap`: angle differences into [-pi, pi) (periodic coordinates), in numpy.  The compiled
  kernels wrap with the same formula (``manifold._wrap_angles``).
"""
from __future__ import annotations

import math
from typing import Iterable, Sequence

import numpy as np

from .errors import QueryError

TWO_PI = 2.0 * math.pi


def index_of(names: Sequence[str], key: int | str, what: str, error: type[Exception] = QueryError) -> int:
    """The index of coordinate ``key`` (a name of ``names``, or an index 0..len-1); ``error``
    (default QueryError) naming ``what`` otherwise."""
    names = tuple(names)
    if isinstance(key, (str, np.str_)):
        if key not in names:
            raise error(f"{what}: unknown coordinate {str(key)!r}; known: {list(names)}")
        return names.index(str(key))
    try:
        k = int(key)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise error(f"{what}: expected a coordinate index or name, got {key!r}") from None
    if isinstance(key, bool) or k != key or not 0 <= k < len(names):
        raise error(f"{what}: coordinate index {key!r} out of range 0..{len(names) - 1}")
    return k


def indices_of(names: Sequence[str], keys: Iterable[int | str], what: str,
               error: type[Exception] = QueryError) -> list[int]:
    """:func:`index_of` of each key."""
    return [index_of(names, k, what, error) for k in keys]


def wrap(d: np.ndarray | float) -> np.ndarray:
    """Angle differences ``d`` wrapped into [-pi, pi) (round to the nearest turn)."""
    d = np.asarray(d, dtype=float)
    return d - TWO_PI * np.round(d / TWO_PI)
