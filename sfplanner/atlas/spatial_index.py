"""A growing spatial index of chart centers (radius queries), with periodic axes.

scipy's ``cKDTree`` is static, so points are kept in a logarithmic forest
(Bentley-Saxe): a buffer of the newest points scanned with numpy plus k-d trees whose
sizes follow a binary counter.  An insertion rebuilds O(log N) points amortised and a
query visits O(log N) trees, so the cost per chart does not grow with the atlas (up to
a log).  Periodic axes (angles) use the trees' toroidal topology (``boxsize``).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .._jit import njit

#: Points scanned by brute force (a compiled loop) before they are put in a tree.
BUFFER = 512


class PointIndex:
    """Radius queries over points of R^n, some axes periodic.

    Parameters
    ----------
    dim:
        Ambient dimension n.
    period:
        (n,) array: the period of each axis (e.g. 2 pi) or 0 for a plain axis.
    """

    def __init__(self, dim: int, period: np.ndarray | None = None) -> None:
        self.dim = int(dim)
        self.period = np.zeros(dim) if period is None else np.asarray(period, dtype=float).copy()
        self._periodic = self.period > 0
        self._pidx = np.nonzero(self._periodic)[0]
        self._pp = self.period[self._pidx]
        self._boxsize = self.period if self._pidx.size else None
        self._P = np.empty((256, self.dim))  # wrapped points, grown by doubling
        self._n = 0
        self._trees: list[tuple[cKDTree, int, int]] = []  # (tree, first id, last id + 1)
        self._buffer_start = 0

    def __len__(self) -> int:
        return self._n

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Map the periodic axes of a point x (n,) into [0, period)."""
        x = np.array(x, dtype=float)
        if self._pidx.size:
            _wrap_into(x, self.period)
        return x

    def add(self, x: np.ndarray) -> int:
        """Insert a point; returns its id (insertion order)."""
        if self._n == self._P.shape[0]:
            P = np.empty((2 * self._n, self.dim))
            P[: self._n] = self._P
            self._P = P
        self._P[self._n] = self.wrap(x)
        self._n += 1
        if self._n - self._buffer_start >= BUFFER:
            self._flush()
        return self._n - 1

    def _flush(self) -> None:
        lo, hi = self._buffer_start, self._n
        # binary counter: merge with the trees no larger than the new block; the trees
        # cover consecutive id ranges, so a merged tree is again one range
        while self._trees and (self._trees[-1][2] - self._trees[-1][1]) <= hi - lo:
            _, lo, _ = self._trees.pop()
        pts = self._P[lo:hi]
        tree = cKDTree(pts, boxsize=self._boxsize) if self._boxsize is not None else cKDTree(pts)
        self._trees.append((tree, lo, hi))
        self._buffer_start = self._n

    def query_radius(self, x: np.ndarray, radius: float) -> list[int]:
        """Ids of the points within ``radius`` of x (periodic distance), sorted."""
        x = self.wrap(x)
        out: list[int] = []
        for tree, lo, _ in self._trees:
            hit = tree.query_ball_point(x, radius)
            if hit:
                out.extend([lo + h for h in hit])
        b0 = self._buffer_start
        if b0 < self._n:
            out.extend(_scan_within(self._P, b0, self._n, x, self.period, radius * radius).tolist())
        out.sort()
        return out

    def _buffer_sq_dist(self, x: np.ndarray) -> np.ndarray:
        """Squared (periodic) distances from a wrapped x to the buffered points."""
        return _sq_dists(self._P, self._buffer_start, self._n, x, self.period)

    def nearest(self, x: np.ndarray, k: int = 8) -> list[int]:
        """Ids of (up to) the k nearest points, nearest first."""
        x = self.wrap(x)
        cand: list[tuple[float, int]] = []
        for tree, lo, hi in self._trees:
            dist, idx = tree.query(x, k=min(k, hi - lo))
            for dd, ii in zip(np.atleast_1d(dist), np.atleast_1d(idx)):
                if np.isfinite(dd):
                    cand.append((float(dd), lo + int(ii)))
        b0 = self._buffer_start
        if b0 < self._n:
            d = np.sqrt(self._buffer_sq_dist(x))
            cand.extend((float(dd), b0 + i) for i, dd in enumerate(d))
        cand.sort()
        return [j for _, j in cand[:k]]


@njit
def _wrap_into(x, period):
    """x (n,) with its periodic axes (period > 0) mapped into [0, period), in place."""
    for k in range(x.shape[0]):
        p = period[k]
        if p > 0.0:
            w = x[k] % p
            x[k] = 0.0 if w >= p else w


@njit
def _sq_dist(P, i, x, period):
    acc = 0.0
    for k in range(x.shape[0]):
        d = P[i, k] - x[k]
        p = period[k]
        if p > 0.0:  # both in [0, p): the nearest image is within half a period
            if d > 0.5 * p:
                d -= p
            elif d < -0.5 * p:
                d += p
        acc += d * d
    return acc


@njit
def _sq_dists(P, lo, hi, x, period):
    """Squared periodic distances from x to the rows lo..hi-1 of P (all wrapped)."""
    out = np.empty(hi - lo)
    for i in range(lo, hi):
        out[i - lo] = _sq_dist(P, i, x, period)
    return out


@njit
def _scan_within(P, lo, hi, x, period, r2):
    """Ids i in lo..hi-1 with |P[i] - x|^2 <= r2 (periodic), ascending."""
    out = np.empty(hi - lo, dtype=np.int64)
    n = 0
    for i in range(lo, hi):
        if _sq_dist(P, i, x, period) <= r2:
            out[n] = i
            n += 1
    return out[:n]
