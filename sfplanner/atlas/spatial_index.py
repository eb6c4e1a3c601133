"""A growing spatial index of chart centers (radius queries), with periodic axes.

scipy's ``cKDTree`` is static, so points are kept in a logarithmic forest
(Bentley-Saxe): a small buffer scanned with numpy plus k-d trees whose sizes follow a
binary counter.  An insertion rebuilds O(log N) points amortised and a query visits
O(log N) trees, so the cost per chart does not grow with the atlas (up to a log).
Periodic axes (angles) use the tree's toroidal topology (``boxsize``).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

BUFFER = 48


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
        self._boxsize = self.period if self._periodic.any() else None
        self._points: list[np.ndarray] = []
        self._trees: list[tuple[cKDTree, np.ndarray]] = []  # (tree, ids)
        self._buffer_start = 0

    def __len__(self) -> int:
        return len(self._points)

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Map the periodic axes of x into [0, period)."""
        if not self._periodic.any():
            return np.asarray(x, dtype=float)
        x = np.array(x, dtype=float)
        p = self.period[self._periodic]
        w = np.mod(x[..., self._periodic], p)
        w[w >= p] = 0.0
        x[..., self._periodic] = w
        return x

    def add(self, x: np.ndarray) -> int:
        """Insert a point; returns its id (insertion order)."""
        self._points.append(self.wrap(x))
        if len(self._points) - self._buffer_start >= BUFFER:
            self._flush()
        return len(self._points) - 1

    def _flush(self) -> None:
        ids = np.arange(self._buffer_start, len(self._points))
        # binary counter: merge with trees no larger than the new block
        while self._trees and self._trees[-1][1].size <= ids.size:
            _, old = self._trees.pop()
            ids = np.concatenate([old, ids])
        ids.sort()
        pts = np.array([self._points[i] for i in ids])
        tree = cKDTree(pts, boxsize=self._boxsize) if self._boxsize is not None else cKDTree(pts)
        self._trees.append((tree, ids))
        self._buffer_start = len(self._points)

    def query_radius(self, x: np.ndarray, radius: float) -> list[int]:
        """Ids of the points within ``radius`` of x (periodic distance), sorted."""
        x = self.wrap(x)
        out: list[int] = []
        for tree, ids in self._trees:
            hit = tree.query_ball_point(x, radius)
            if hit:
                out.extend(ids[hit].tolist())
        if self._buffer_start < len(self._points):
            pts = np.array(self._points[self._buffer_start:])
            diff = pts - x
            if self._periodic.any():
                p = self.period[self._periodic]
                dp = diff[:, self._periodic]
                diff[:, self._periodic] = dp - p * np.round(dp / p)
            near = np.nonzero(np.einsum("ij,ij->i", diff, diff) <= radius * radius)[0]
            out.extend((near + self._buffer_start).tolist())
        out.sort()
        return out

    def nearest(self, x: np.ndarray, k: int = 8) -> list[int]:
        """Ids of (up to) the k nearest points, nearest first."""
        x = self.wrap(x)
        cand: list[tuple[float, int]] = []
        for tree, ids in self._trees:
            dist, idx = tree.query(x, k=min(k, ids.size))
            dist = np.atleast_1d(dist)
            idx = np.atleast_1d(idx)
            cand.extend((float(dd), int(ids[ii])) for dd, ii in zip(dist, idx) if np.isfinite(dd))
        for j in range(self._buffer_start, len(self._points)):
            diff = self._points[j] - x
            if self._periodic.any():
                p = self.period[self._periodic]
                diff[self._periodic] -= p * np.round(diff[self._periodic] / p)
            cand.append((float(np.linalg.norm(diff)), j))
        cand.sort()
        return [j for _, j in cand[:k]]
