"""Coordinates by name or index, and angle differences: one home for each (engine level).

* :func:`index_of` / :func:`indices_of`: a coordinate's index from its name or index, with the
  error that names what was being read and the known names (never a bare ``ValueError``);
* angle differences into [-pi, pi] (the nearest turn, ``d - p round(d / p)``): :func:`wrap` in
  numpy; in the compiled kernels :func:`wrap_diff` (one difference, any period) and
  :func:`wrap_columns` (columns of an array in place).  The same formula, bit for bit.
"""
from __future__ import annotations

import math
from typing import Iterable, Sequence

import numpy as np

from ._jit import njit
from .errors import QueryError

TWO_PI = 2.0 * math.pi


def index_of(names: Sequence[str], key: int | str, what: str, error: type[Exception] = QueryError,
             noun: str = "coordinate") -> int:
    """The index of ``key`` (a name of ``names``, or an index 0..len-1); otherwise ``error``
    (default QueryError) naming ``what``, the key and the known names (``noun``: what a name
    names, "coordinate" or "joint")."""
    names = tuple(names)
    if isinstance(key, (str, np.str_)):
        if key not in names:
            raise error(f"{what}: unknown {noun} {str(key)!r}; known: {list(names)}")
        return names.index(str(key))
    try:
        k = int(key)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise error(f"{what}: expected a {noun} index or name, got {key!r}") from None
    if isinstance(key, bool) or k != key or not 0 <= k < len(names):
        raise error(f"{what}: {noun} index {key!r} out of range 0..{len(names) - 1}")
    return k


def indices_of(names: Sequence[str], keys: Iterable[int | str], what: str,
               error: type[Exception] = QueryError, noun: str = "coordinate") -> list[int]:
    """:func:`index_of` of each key."""
    return [index_of(names, k, what, error, noun) for k in keys]


def wrap(d: np.ndarray | float) -> np.ndarray:
    """Angle differences ``d`` wrapped into [-pi, pi] (round to the nearest turn)."""
    d = np.asarray(d, dtype=float)
    return d - TWO_PI * np.round(d / TWO_PI)


@njit
def wrap_diff(v, period):
    """A coordinate difference v wrapped to the nearest image, ``v - period round(v / period)``
    (into [-period/2, period/2]), when ``period > 0`` (a periodic coordinate); else v.  For the
    compiled kernels (numba inlines it)."""
    if period > 0.0:
        return v - period * np.round(v / period)
    return v


@njit
def wrap_columns(D, idx):
    """Columns idx (int64) of D (m, n), angle differences, wrapped into [-pi, pi] in place."""
    for i in range(D.shape[0]):
        for t in range(idx.shape[0]):
            k = idx[t]
            D[i, k] = wrap_diff(D[i, k], TWO_PI)
