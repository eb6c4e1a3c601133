"""sfplanner on the benchmark queries: timed runs, the independent check, the winding."""
from __future__ import annotations

import math
import time

import numpy as np

import sfplanner as sf

from .check import check_path, x_length
from .problems import Query


def run_once(q: Query, **options) -> dict:
    """One timed sf.plan on the query (``options`` are extra keywords, e.g. heuristic_weight)."""
    mech = q.make_mechanism()
    c0, t0 = time.process_time(), time.perf_counter()
    res = sf.plan(mech, q.q_start, q.q_goal, **q.plan_kwargs(), **options)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    out = {"planner": "sfplanner", "status": res.status, "seconds": wall, "cpu_seconds": cpu,
           "plan_seconds": res.seconds,
           "charts": int(res.n_charts), "message": res.message}
    if res.found:
        man = res.atlas.manifold
        x_s, x_g = q.endpoints(man)
        X = np.column_stack([res.path, res.b / man.b_scale])  # the manifold's own x = [q, b / b_scale]
        out["length"] = float(res.length)
        out["q_length"] = float(np.sum(np.linalg.norm(man.diff(res.path[1:], res.path[:-1])[:, : man.nq], axis=1)))
        out["length_recomputed"] = x_length(X)
        out["path_points"] = int(len(X))
        out["chart_path"] = int(len(res.chart_path))
        out["check"] = check_path(man, X, x_s, x_g, res.parameters["path_step"], fixed=q.fixed or None)
        # the 2 pi copy of the goal the (unwrapped) path ends at: OMPL needs it given
        turns = np.round((res.path[-1] - x_g[: man.nq]) / (2 * math.pi)).astype(int)
        turns[~man.is_periodic[: man.nq]] = 0
        out["goal_turns"] = turns.tolist()
        if not out["check"]["ok"]:
            out["status"] = "invalid"
    return out


def run(q: Query, repeats: int, **options) -> list[dict]:
    return [run_once(q, **options) for _ in range(repeats)]
