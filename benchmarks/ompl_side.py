"""OMPL's constrained planners on the benchmark queries (one run per process).

The constraint subclasses ``ompl.base.Constraint`` and evaluates the very
:class:`sfplanner.Manifold` sfplanner plans on: ``F = [Phi; fixed; det(Phi_y) b - 1]``
and its exact Jacobian, on the ambient x = [q, b] (OMPL sees every coordinate as a
plain real).  Each run is a fresh process (``python -m benchmarks.ompl_side ...``) so
that the seed of OMPL's random number generator is set before any sampling.

Configurations: ``atlas_rrtconnect`` (AtlasStateSpace + RRTConnect), ``atlas_prm``
(AtlasStateSpace + PRM), ``tb_rrtconnect`` (TangentBundleStateSpace + RRTConnect),
all with OMPL's default atlas parameters and the constraint tolerance below.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

CONFIGS = ("atlas_rrtconnect", "atlas_prm", "tb_rrtconnect")
#: Constraint tolerance of OMPL's projection (its default is 1e-4); paths are checked at 1e-7.
TOLERANCE = 1e-9
#: Bounds given to OMPL for periodic coordinates without finite bounds: a full turn either
#: side of the start's value (OMPL sees the angles as plain reals).
ANGLE_BOUND = 2 * math.pi

GOALS = ("raw", "nearest", "winding")


def ambient_bounds(man, x_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array(man.lower, dtype=float)
    hi = np.array(man.upper, dtype=float)
    free = ~np.isfinite(lo) | ~np.isfinite(hi)
    lo[free] = x_s[free] - ANGLE_BOUND
    hi[free] = x_s[free] + ANGLE_BOUND
    return lo, hi


def goal_copy(man, x_s: np.ndarray, x_g: np.ndarray, variant: str, turns=None) -> np.ndarray:
    """The goal as OMPL is given it.

    ``raw``: the angles as the query gives them; ``nearest``: each periodic angle moved to
    the 2 pi copy nearest the start; ``winding``: the copy ``x_g + 2 pi turns`` (the
    winding of sfplanner's path, which the caller passes).
    """
    from . import problems

    if variant == "raw":
        return x_g.copy()
    if variant == "nearest":
        return problems.nearest_copy(man, x_s, x_g)
    if variant == "winding":
        return x_g + 2 * math.pi * np.asarray(turns, dtype=float) * man.is_periodic
    raise SystemExit(f"unknown goal variant {variant!r}; known: {GOALS}")


def run_one(query_name: str, config: str, goal_variant: str, seed: int, budget: float,
            simplify_budget: float, turns=None, query=None) -> dict:
    """One OMPL run on the named query (or on ``query``, a :class:`problems.Query`, when given)."""
    from ompl import base as ob, geometric as og, util as ou

    from . import problems
    from .check import check_path, x_length

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed))
    q = query if query is not None else problems.get([query_name])[0]
    man = q.manifold()
    x_s, x_g = q.endpoints(man)
    x_g = goal_copy(man, x_s, x_g, goal_variant, turns)
    nx, nf = man.nx, man.nf

    class ManifoldConstraint(ob.Constraint):
        def __init__(self):
            super().__init__(nx, nf, TOLERANCE)

        def function(self, x, out):
            out[:] = man.F(np.asarray(x))

        def jacobian(self, x, out):
            out[:, :] = man.F_and_jacobian(np.asarray(x))[1]

    lo, hi = ambient_bounds(man, x_s)
    rv = ob.RealVectorStateSpace(nx)
    bounds = ob.RealVectorBounds(nx)
    for i in range(nx):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    rv.setBounds(bounds)
    constraint = ManifoldConstraint()
    if config.startswith("atlas"):
        css = ob.AtlasStateSpace(rv, constraint)
        si = ob.ConstrainedSpaceInformation(css)
    elif config.startswith("tb"):
        css = ob.TangentBundleStateSpace(rv, constraint)
        si = ob.TangentBundleSpaceInformation(css)
    else:
        raise SystemExit(f"unknown OMPL configuration {config!r}; known: {CONFIGS}")
    ss = og.SimpleSetup(si)
    ib = nx - 1
    b_bound = float(man.upper[-1])  # b_max / b_scale: the bound on x's last coordinate
    ss.setStateValidityChecker(lambda s: abs(s[ib]) <= b_bound)
    start, goal = css.allocState(), css.allocState()
    start.copy([float(v) for v in x_s])
    goal.copy([float(v) for v in x_g])
    css.anchorChart(start)
    css.anchorChart(goal)
    ss.setStartAndGoalStates(start, goal)
    planner = og.PRM(si) if config.endswith("prm") else og.RRTConnect(si)
    ss.setPlanner(planner)
    ss.setup()
    params = {"delta": css.getDelta(), "lambda": css.getLambda(), "epsilon": css.getEpsilon(),
              "rho": css.getRho(), "alpha": css.getAlpha(), "exploration": css.getExploration(),
              "tolerance": TOLERANCE, "angle_bounds": "start +- 2 pi",
              "goal_x": [float(v) for v in x_g]}
    c0, t0 = time.process_time(), time.perf_counter()
    status = ss.solve(float(budget))
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    exact = bool(ss.haveExactSolutionPath())
    out = {"planner": "ompl", "config": config, "goal": goal_variant, "seed": int(seed), "budget": budget,
           "ompl_status": str(status), "status": "found" if exact else "timeout", "seconds": seconds, "cpu_seconds": cpu,
           "charts": int(css.getChartCount()), "parameters": params}
    if not exact:
        if "Timeout" not in str(status) and "Approximate" not in str(status):
            out["status"] = "failed"
        return out
    path = ss.getSolutionPath()
    out["raw_vertices"] = int(path.getStateCount())
    t1 = time.perf_counter()
    ss.simplifySolution(float(simplify_budget))
    out["simplify_seconds"] = time.perf_counter() - t1
    simplified = og.PathGeometric(ss.getSolutionPath())
    out["simplified_vertices"] = int(simplified.getStateCount())
    # dense resampling on the manifold: OMPL's own (geodesic) interpolation, refined until
    # consecutive points are at most `step` apart (sfplanner's path_step = r / 4)
    step = q.r / 4
    count = int(math.ceil(simplified.length() / step)) + 2
    X = None
    for _ in range(5):
        dense = og.PathGeometric(simplified)
        dense.interpolate(count)
        X = np.array([[dense.getState(i)[k] for k in range(nx)] for i in range(dense.getStateCount())])
        if np.linalg.norm(np.diff(X, axis=0), axis=1).max() <= step:
            break
        count *= 2
    out["length"] = x_length(X)
    out["q_length"] = x_length(X[:, : man.nq])  # the configuration coordinates only
    out["check"] = check_path(man, X, x_s, x_g, step, fixed=q.fixed or None)
    if not out["check"]["ok"]:
        out["status"] = "invalid"
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("query")
    ap.add_argument("config", choices=CONFIGS)
    ap.add_argument("goal", choices=GOALS)
    ap.add_argument("seed", type=int)
    ap.add_argument("budget", type=float)
    ap.add_argument("--simplify", type=float, default=1.0)
    ap.add_argument("--turns", default="", help="comma-separated 2 pi turns per coordinate (goal 'winding')")
    a = ap.parse_args(argv)
    turns = [int(t) for t in a.turns.split(",")] + [0] if a.turns else None
    res = run_one(a.query, a.config, a.goal, a.seed, a.budget, a.simplify, turns)
    sys.stdout.write("\nRESULT " + json.dumps(res) + "\n")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    import os

    code = main()
    # nanobind reports leaked instances at interpreter exit; skip the teardown
    os._exit(code)
