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

#: Points scanned by brute force before they are put in a tree.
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
        """Map the periodic axes of x into [0, period)."""
        x = np.array(x, dtype=float)
        if self._pidx.size:
            w = np.mod(x[..., self._pidx], self._pp)
            w[w >= self._pp] = 0.0
            x[..., self._pidx] = w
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
            near = np.flatnonzero(self._buffer_sq_dist(x) <= radius * radius)
            out.extend((near + b0).tolist())
        out.sort()
        return out

    def _buffer_sq_dist(self, x: np.ndarray) -> np.ndarray:
        """Squared (periodic) distances from a wrapped x to the buffered points."""
        diff = self._P[self._buffer_start:self._n] - x
        if self._pidx.size:
            dp = diff[:, self._pidx]
            diff[:, self._pidx] = dp - self._pp * np.round(dp / self._pp)
        return np.einsum("ij,ij->i", diff, diff)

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
