"""A growing spatial index of chart centers (radius queries), with periodic axes.

Points are kept in a logarithmic forest (Bentley-Saxe): a buffer of the newest points,
scanned by brute force, plus static k-d trees over consecutive id ranges whose sizes
follow a binary counter.  An insertion rebuilds O(log N) points amortised and a query
visits O(log N) trees, so the cost per chart does not grow with the atlas (up to a log).

The trees are implicit (a permutation of the ids laid out by median splits along the
widest coordinate, and the bounding box of the range each median splits) and live in
shared arrays, so one compiled call answers a query over every tree and the buffer,
pruning every range whose box lies farther than the radius.  Periodic axes (angles) are
wrapped into [0, period) and measured the shorter way round.
"""
from __future__ import annotations

import numpy as np

from .._jit import njit

#: Points scanned by brute force (a compiled loop) before they are put in a tree.
BUFFER = 256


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
        self._any_periodic = bool(self._periodic.any())
        self._P = np.empty((256, self.dim))  # wrapped points, grown by doubling
        self._perm = np.empty(256, dtype=np.int64)  # the trees' layouts: ids in k-d order per range
        self._lo = np.empty((256, self.dim))  # bounding box of the range whose median sits at each position
        self._hi = np.empty((256, self.dim))
        self._out = np.empty(256, dtype=np.int64)  # query results
        self._n = 0
        self._trees: list[tuple[int, int]] = []  # (first id, last id + 1), consecutive ranges
        self._tree_lo = np.zeros(0, dtype=np.int64)
        self._tree_hi = np.zeros(0, dtype=np.int64)
        self._buffer_start = 0

    def __len__(self) -> int:
        return self._n

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Map the periodic axes of a point x (n,) into [0, period)."""
        x = np.array(x, dtype=float)
        if self._any_periodic:
            _wrap_into(x, self.period)
        return x

    def add(self, x: np.ndarray) -> int:
        """Insert a point; returns its id (insertion order)."""
        if self._n == self._P.shape[0]:
            cap = 2 * self._n
            P = np.empty((cap, self.dim))
            P[: self._n] = self._P
            self._P = P
            for name in ("_perm", "_lo", "_hi"):
                old = getattr(self, name)
                a = np.empty((cap,) + old.shape[1:], dtype=old.dtype)
                a[: self._n] = old[: self._n]
                setattr(self, name, a)
            self._out = np.empty(cap, dtype=np.int64)
        self._P[self._n] = self.wrap(x)
        self._n += 1
        if self._n - self._buffer_start >= BUFFER:
            self._flush()
        return self._n - 1

    def _flush(self) -> None:
        lo, hi = self._buffer_start, self._n
        # binary counter: merge with the trees no larger than the new block; the trees
        # cover consecutive id ranges, so a merged tree is again one range
        while self._trees and (self._trees[-1][1] - self._trees[-1][0]) <= hi - lo:
            lo, _ = self._trees.pop()
        _build(self._P, self._perm, self._lo, self._hi, lo, hi)
        self._trees.append((lo, hi))
        self._tree_lo = np.array([t[0] for t in self._trees], dtype=np.int64)
        self._tree_hi = np.array([t[1] for t in self._trees], dtype=np.int64)
        self._buffer_start = self._n

    def query_radius(self, x: np.ndarray, radius: float) -> list[int]:
        """Ids of the points within ``radius`` of x (periodic distance), sorted."""
        cnt = _query(self._P, self._perm, self._lo, self._hi, self._tree_lo, self._tree_hi, self._buffer_start, self._n,
                     self.wrap(x), self.period, float(radius), self._out)
        return np.sort(self._out[:cnt]).tolist()

    def nearest(self, x: np.ndarray, k: int = 8) -> list[int]:
        """Ids of (up to) the k nearest points, nearest first (a brute-force scan)."""
        d2 = _sq_dists(self._P, 0, self._n, self.wrap(x), self.period)
        return np.argsort(d2, kind="stable")[:k].tolist()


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
def _build(P, perm, lo_box, hi_box, lo, hi):
    """Lay out the ids lo..hi-1 as an implicit k-d tree in perm[lo:hi]: the median of each
    range [a, b) sits at (a + b) // 2 with the range's bounding box (in wrapped coordinates)
    in lo_box/hi_box at that position; a range is split along its widest coordinate, the
    left half holding the smaller values."""
    n_dim = P.shape[1]
    for t in range(lo, hi):
        perm[t] = t
    stack = [(lo, hi)]
    while len(stack) > 0:
        a, b = stack.pop()
        if a >= b:
            continue
        m = (a + b) // 2
        best, spread = 0, -1.0
        for k in range(n_dim):
            mn, mx = np.inf, -np.inf
            for t in range(a, b):
                v = P[perm[t], k]
                if v < mn:
                    mn = v
                if v > mx:
                    mx = v
            lo_box[m, k] = mn
            hi_box[m, k] = mx
            if mx - mn > spread:
                best, spread = k, mx - mn
        if b - a == 1:
            continue
        keys = np.empty(b - a)
        for t in range(a, b):
            keys[t - a] = P[perm[t], best]
        order = np.argsort(keys, kind="mergesort")
        ids = perm[a:b].copy()
        for t in range(b - a):
            perm[a + t] = ids[order[t]]
        stack.append((a, m))
        stack.append((m + 1, b))


@njit
def _box_sq_dist(lo_box, hi_box, m, x, period):
    """Squared (periodic) distance from x to the box at position m (0 inside)."""
    acc = 0.0
    for k in range(x.shape[0]):
        lo, hi, v = lo_box[m, k], hi_box[m, k], x[k]
        if lo <= v <= hi:
            continue
        g = lo - v if v < lo else v - hi
        p = period[k]
        if p > 0.0:  # the way round the circle may be shorter
            g2 = p - (hi - v) if v < lo else p - (v - lo)
            if g2 < g:
                g = g2
        acc += g * g
    return acc


@njit
def _query(P, perm, lo_box, hi_box, tree_lo, tree_hi, buf_lo, n, x, period, radius, out):
    """Write into out the ids within radius of x (periodic distance) over every tree and the
    buffer (rows buf_lo..n-1); returns how many (unsorted)."""
    r2 = radius * radius
    cnt = 0
    for t in range(tree_lo.shape[0]):
        stack = [(tree_lo[t], tree_hi[t])]
        while len(stack) > 0:
            a, b = stack.pop()
            if a >= b:
                continue
            m = (a + b) // 2
            if _box_sq_dist(lo_box, hi_box, m, x, period) > r2:
                continue
            pid = perm[m]
            if _sq_dist(P, pid, x, period) <= r2:
                out[cnt] = pid
                cnt += 1
            if b - a > 1:
                stack.append((a, m))
                stack.append((m + 1, b))
    for i in range(buf_lo, n):
        if _sq_dist(P, i, x, period) <= r2:
            out[cnt] = i
            cnt += 1
    return cnt
