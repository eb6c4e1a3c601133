"""A* over the chart graph (paper Algorithm 1).

Cost and heuristic are Euclidean distances between chart centers in x-space (periodic
coordinates wrapped), so the search returns the shortest path through chart centers
at the atlas's resolution.  Charts are expanded lazily, when they are extracted from
the heap (line 13), so a query only builds the part of the atlas it needs.
"""
from __future__ import annotations

import heapq
import math

import numpy as np

from ._jit import njit
from .coords import wrap_diff
from .atlas.atlas import Atlas


def astar(atlas: Atlas, start: int, goal: int, *, expand: bool = True,
          blocked: set[tuple[int, int]] | None = None, weight: float = 1.0) -> list[int] | None:
    """Chart ids from start to goal, or None when the start's component is exhausted.

    ``expand`` grows the atlas from extracted charts (raises BudgetExhausted when the
    budget runs out); with ``expand=False`` only the existing graph is searched.
    ``blocked`` holds directed edges ``(i, j)`` known to be unusable.  ``weight`` > 1
    inflates the heuristic (weighted A*: fewer charts, a path at most ``weight`` times
    longer than the shortest through chart centers); 1 is the paper's A*.
    """
    man = atlas.manifold
    charts = atlas.charts
    blocked = blocked or set()
    x_goal = charts[goal].center
    period = man.period
    g = {start: 0.0}
    parent = {start: -1}
    closed: set[int] = set()
    heap = [(weight * man.distance(charts[start].center, x_goal), 0, start)]
    tie = 1
    while heap:
        _, _, i = heapq.heappop(heap)
        if i in closed:
            continue
        if i == goal:
            path = [i]
            while parent[path[-1]] >= 0:
                path.append(parent[path[-1]])
            return path[::-1]
        closed.add(i)
        ci = charts[i]
        if not ci.in_domain:
            continue
        if expand and ci.is_open():
            atlas.expand(i)
        gi = g[i]
        nbrs = [j for j in ci.neighbors if j not in closed and charts[j].in_domain and (i, j) not in blocked]
        if not nbrs:
            continue
        cost, est = _costs(atlas.centers, np.array(nbrs), ci.center, x_goal, period, gi, weight)
        for j, t, f in zip(nbrs, cost.tolist(), est.tolist()):
            if t < g.get(j, math.inf):
                g[j] = t
                parent[j] = i
                heapq.heappush(heap, (f, tie, j))
                tie += 1
    return None


@njit
def _costs(C, nbrs, x_i, x_goal, period, g_i, weight):
    """For each chart j in nbrs: g_i + |x_j - x_i| and that plus weight |x_j - x_goal|
    (Euclidean, periodic coordinates wrapped to the nearest 2 pi image)."""
    K = nbrs.shape[0]
    n = x_i.shape[0]
    cost = np.empty(K)
    est = np.empty(K)
    for t in range(K):
        j = nbrs[t]
        a = 0.0
        b = 0.0
        for k in range(n):
            da = wrap_diff(C[j, k] - x_i[k], period[k])
            db = wrap_diff(C[j, k] - x_goal[k], period[k])
            a += da * da
            b += db * db
        cost[t] = g_i + np.sqrt(a)
        est[t] = cost[t] + weight * np.sqrt(b)
    return cost, est
