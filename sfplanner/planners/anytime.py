"""An anytime planner: weighted A* with decreasing weights on one growing atlas.

The simple, honest version of "a first path fast, then better while time remains": the
paper's A* (:func:`sfplanner.search.astar`) is run with the heuristic weights
:data:`WEIGHTS`, largest first, on the same atlas (charts made by one run are reused by the
next).  A run with weight w returns a chain of chart centers at most w times as long as the
shortest one (at the atlas's resolution), so each answer gives a lower bound ``cost / w`` on
that shortest cost; the result's ``stats["bound"]`` is the best chain's cost over the best
lower bound (at most the last weight; 1 after the w = 1 run: the paper's A* optimum).  The
path returned is the shortest verified dense path found (shortcut on M as with the A*).

Stopping (``time_limit``/``max_charts``) at any moment returns the best path so far with its
bound; without a path, ``budget_exhausted``.  A weighted A* that exhausts the start's
component is still a proof: ``no_path``.  ``progress`` receives, after each answer,
``{"weight", "bound", "length", "charts", "seconds"}`` (and the atlas's own growth reports).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..atlas.atlas import Atlas, BudgetExhausted
from ..manifold import Manifold
from . import _common

#: The heuristic weights, in the order they are run.
WEIGHTS = (5.0, 2.0, 1.5, 1.2, 1.0)


def _chain_cost(atlas: Atlas, chain: list[int]) -> float:
    man = atlas.manifold
    C = atlas.centers
    return float(sum(man.distance(C[a], C[b]) for a, b in zip(chain[:-1], chain[1:])))


def plan_anytime(man: Manifold, opts, x_s: np.ndarray, x_g: np.ndarray, *, q_start, q_goal, step: float,
                 smooth: bool, seed, t0: float, params: dict, progress=None, weights=WEIGHTS):
    """``sf.plan(..., planner="anytime")`` (see the module docstring); ``seed`` is unused (deterministic)."""
    from ..planner import _center_legs, _search_and_follow

    atlas = Atlas(man, opts)
    atlas.progress = progress
    if opts.time_limit is not None:
        atlas.deadline = t0 + opts.time_limit
    s = atlas.chart_at(x_s, which="start")
    g = atlas.chart_at(x_g, which="goal") if man.distance(x_s, x_g) > 0 else s
    best_pts, best_len, best_cost, lower = None, math.inf, math.inf, 0.0
    history: list[dict] = []
    stopped = None
    exhausted = False
    unproven = False  # the search ended with numerical failures, or gave up: "no path" is not proven
    try:
        for w in weights:
            chain, pts, n_blocked, failures, gave_up = _search_and_follow(
                atlas, s, g, step, expand=True, legs_for=lambda ch: _center_legs(atlas, ch), weight=w, smooth=smooth)
            if chain is None:
                exhausted = True
                unproven = gave_up or bool(failures) or n_blocked > 0 or atlas.n_numerical_failures > 0
                break
            if len(pts) < 2:
                pts = [x_s, x_g]
            cost = _chain_cost(atlas, chain)
            lower = max(lower, cost / w)
            best_cost = min(best_cost, cost)
            why = _common.path_problems(man, pts, x_s, x_g, step)
            length = _common._length(man, pts)
            if not why and length < best_len:
                best_pts, best_len = pts, length
            bound = best_cost / lower if lower > 0 else 1.0
            entry = {"weight": w, "chain_cost": cost, "length": length, "verified": not why, "bound": bound,
                     "charts": len(atlas), "seconds": time.perf_counter() - t0}
            history.append(entry)
            if progress is not None:
                progress({k: entry[k] for k in ("weight", "bound", "length", "charts", "seconds")})
    except BudgetExhausted as exc:
        stopped = str(exc)
    finally:
        atlas.deadline = None
        atlas.progress = None
    bound = history[-1]["bound"] if history else math.nan
    stats = {"bound": bound, "history": history, "charts": len(atlas), "stopped": stopped}
    if best_pts is None:
        if exhausted and not history and unproven:
            return _empty_atlas(man, "inconclusive", f"inconclusive: the search ended ({len(atlas)} charts) with "
                                "expansions/transitions that failed for numerical reasons; this proves nothing: "
                                "try a smaller r", atlas, t0, params, stats)
        if exhausted and not history:
            return _empty_atlas(man, "no_path", f"no path: the start's singularity-free component was exhausted "
                                f"({len(atlas)} charts) at r = {opts.r:g} (weighted A*, w = {weights[0]:g})",
                                atlas, t0, params, stats)
        why = stopped or "no answer passed the path check"
        return _empty_atlas(man, "budget_exhausted", f"budget exhausted ({why}) before a first path; no conclusion",
                            atlas, t0, params, stats)
    msg = (f"found (anytime): the best of {len(history)} weighted A* answers, bound {bound:.3g} on the chart "
           f"path's length over the shortest at this resolution; {len(atlas)} charts")
    if stopped:
        msg += f"; stopped: {stopped}"
    return _common.result(man, best_pts, x_s=x_s, message=msg, n_charts=len(atlas), t0=t0, params=params,
                          stats=stats, atlas=atlas)


def _empty_atlas(man, status, message, atlas, t0, params, stats):
    return _common.empty(man, status, message, n_charts=len(atlas), t0=t0, params=params, stats=stats,
                         atlas=atlas)
