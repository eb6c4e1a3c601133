"""A* over the chart graph (paper Algorithm 1).

Cost and heuristic are Euclidean distances between chart centers in x-space (periodic
coordinates wrapped), so the search returns the shortest path through chart centers
at the atlas's resolution.  Charts are expanded lazily, when they are extracted from
the heap (line 13), so a query only builds the part of the atlas it needs.
"""
from __future__ import annotations

import heapq
import math
from typing import Callable

import numpy as np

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
        C = atlas._C[nbrs]
        step = man.diff(C, ci.center)
        to_goal = man.diff(C, x_goal)
        cost = np.sqrt(np.einsum("ij,ij->i", step, step)) + gi
        est = cost + weight * np.sqrt(np.einsum("ij,ij->i", to_goal, to_goal))
        for j, t, f in zip(nbrs, cost.tolist(), est.tolist()):
            if t < g.get(j, math.inf):
                g[j] = t
                parent[j] = i
                heapq.heappush(heap, (f, tie, j))
                tie += 1
    return None
