"""The same mechanism given five ways (and phi + J with quasi-Newton), side by side in one run (issue 11, item 3):

    python -m benchmarks.derivatives [--quick] [--repeats N] [--only NAME ...] [--no-ompl]

``phi`` (NumPy phi only: complex-step Jacobian, Hessian from it), ``phi+J`` (phi and a NumPy
jacobian), ``phi+J+H`` (all three as NumPy functions), ``sympy`` (``ImplicitMechanism.from_sympy``:
generated, compiled kernel) and ``hand-fused`` (the package's hand-written numba kernel, the
baseline), on the sinusoid query and the 3-RRR queries of Figs. 11 and 12 (the functions are
those of ``tests/implicit_models.py``). For each: construction time (derivative checks included),
time to path (median process time of the runs after one untimed warm-up, every variant
run once per round; wall time too), charts,
time per chart and its ratio to hand-fused, the path's length and the independent check of
:mod:`benchmarks.check`; then, in one more (counting) plan per variant, the evaluations of the
mechanism per chart and the cost of one call of each form (:func:`evaluations`), which bound
what the callbacks' per-chart cost can be.  ``phi+J qn`` is ``phi+J`` with ``quasi_newton=True``.
With ``ompl`` importable, OMPL's AtlasStateSpace + RRTConnect runs in the same invocation on the
same Manifold (F and F_x from the same Python callbacks, ``phi+J``, and from the hand-fused kernel),
seeds 1..N, one subprocess each. Writes
``benchmarks/results/derivatives.json`` and regenerates docs/benchmarks.md when the other results
are there (``python -m benchmarks.report``).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time

from .run import DOC, RESULTS, ROOT, machine

VARIANTS = ("phi", "phi+J", "phi+J qn", "phi+J+H", "phi compiled", "phi+J compiled", "sympy", "hand-fused")
QUERIES = ("sinusoid", "rrr_fixed", "rrr_mode_change")
#: The issue's targets: time per chart at most this many times hand-fused's.
TARGETS = {"phi": 3.0, "phi+J": 1.5, "phi compiled": 3.0, "phi+J compiled": 1.5, "sympy": 1.2}
OMPL_VARIANTS = ("phi+J", "hand-fused")


def _models():
    sys.path.insert(0, str(ROOT / "tests"))
    import implicit_models

    return implicit_models


def build(query: str, variant: str):
    """The mechanism of ``query`` given as ``variant`` (built fresh; "phi+J qn": phi+J with quasi_newton)."""
    m = _models()
    table = m.sinusoid_builders() if query == "sinusoid" else m.rrr_builders()
    mech = table[variant.removesuffix(" qn")]()
    if variant.endswith(" qn"):
        mech.quasi_newton = True
    return mech


def evaluations(query: str, variant: str, mech=None) -> dict:
    """How often one plan evaluates the mechanism and what one evaluation costs: counts per chart of
    the order-2 evaluations (phi, J, dPhi_y/dq: evaluate_for_det, evaluate(q, 2) or evaluate_into),
    the order-1 ones (phi, J) and the rows of the batched whole-path checks (evaluate_rows), and the
    least us of one call of each form at the query's start (timeit, process time, best of 5; rows: per
    row of a 64-row order-2 call)."""
    import timeit

    import numpy as np

    import sfplanner as sf

    mech = build(query, variant) if mech is None else mech  # (its methods get counting wrappers: the last use)
    counts = {"order2": 0, "order1": 0, "rows": 0}

    def counted(fn, key, order_arg=False):
        def wrapper(*a):
            if order_arg:
                counts["order2" if a[1] == 2 else "order1"] += 1
            elif key == "rows":
                counts["rows"] += len(a[0])
            else:
                counts[key] += 1
            return fn(*a)
        return wrapper

    calls = {}
    q = np.asarray(problem(query, mech).q_start, dtype=float)
    if getattr(mech, "evaluate_into", None) is not None:
        into, params = mech.evaluate_into, mech.evaluate_params
        out = (np.empty(mech.ne), np.empty((mech.ne, mech.nq)), np.empty((mech.ne, mech.nq, mech.nq)))
        calls["order2"] = lambda: into(q, params, *out)
        mech.evaluate_into = counted(into, "order2")
    else:
        ev, det = mech.evaluate, mech.evaluate_for_det
        calls["order1"] = lambda: ev(q, 1)
        calls["order2"] = (lambda: det(q)) if det is not None else (lambda: ev(q, 2))
        if det is not None:
            mech.evaluate_for_det = counted(det, "order2")
        mech.evaluate = counted(ev, None, order_arg=True)
        rows_fn = getattr(mech, "evaluate_rows", None)
        if rows_fn is not None:
            Q = np.tile(q, (64, 1))
            calls["rows"] = lambda: rows_fn(Q, 2)
            mech.evaluate_rows = counted(rows_fn, "rows")
    pq = problem(query, mech)
    charts = max(1, sf.plan(mech, pq.q_start, pq.q_goal, **pq.plan_kwargs()).n_charts)
    us = {}
    for key, fn in calls.items():
        n = {"order1": 2000, "order2": 400, "rows": 10}[key]
        best = min(timeit.repeat(fn, timer=time.process_time, number=n, repeat=5))  # process time, as the plans
        us[key] = 1e6 * best / n / (64 if key == "rows" else 1)
    return {"per_chart": {k: v / charts for k, v in counts.items()}, "us_per_call": us}


def problem(query: str, mech):
    from . import problems

    return dataclasses.replace(problems.get([query])[0], make_mechanism=lambda: mech)


def measure(query: str, repeats: int) -> list[dict]:
    """Every variant on ``query``: built, one untimed warm-up plan each, then ``repeats`` rounds
    that run each variant once in turn (so that a change of the machine's load hits all alike)."""
    from . import sf_side

    probs, built = {}, {}
    for variant in VARIANTS:
        t0 = time.perf_counter()
        mech = build(query, variant)
        built[variant] = (time.perf_counter() - t0, mech)
        probs[variant] = problem(query, mech)
        sf_side.run_once(probs[variant])  # warm-up: compiled kernels loaded, caches filled
    runs = {v: [] for v in VARIANTS}
    for _ in range(repeats):
        for variant in VARIANTS:
            runs[variant].append(sf_side.run_once(probs[variant]))
    rows = []
    for variant in VARIANTS:
        rs, first = runs[variant], runs[variant][0]
        ev = evaluations(query, variant, built[variant][1])  # the same object: no second compile=True build
        cpu = statistics.median(r["cpu_seconds"] for r in rs)
        rows.append({"variant": variant, "derivatives": getattr(built[variant][1], "derivatives", None),
                     "build_seconds": built[variant][0], "status": first["status"], "charts": first["charts"],
                     "seconds_median": statistics.median(r["seconds"] for r in rs), "cpu_seconds_median": cpu,
                     "us_per_chart": 1e6 * cpu / max(1, first["charts"]), "length": first.get("length"),
                     "check_ok": first.get("check", {}).get("ok"), "runs": len(rs),
                     "goal_turns": first.get("goal_turns"), "evaluations": ev})
    return rows


def ompl_one(query: str, variant: str, seed: int, budget: float, turns: str) -> dict:
    """One OMPL AtlasStateSpace + RRTConnect run (called in a subprocess). ``turns``: the 2 pi turns
    per coordinate of the goal copy sfplanner's path reaches ("" for the goal as given), as
    benchmarks.run gives OMPL (its "winding" goal)."""
    from . import ompl_side

    q = problem(query, build(query, variant))
    tr = [int(t) for t in turns.split(",")] + [0] if turns else None
    return ompl_side.run_one(query, "atlas_rrtconnect", "winding" if tr else "raw", seed, budget, 1.0, tr, query=q)


def ompl_runs(query: str, variant: str, seeds: int, budget: float, turns) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    runs = []
    for seed in range(1, seeds + 1):
        tr = ",".join(str(int(t)) for t in turns) if turns is not None and any(turns) else ""
        cmd = [sys.executable, "-m", "benchmarks.derivatives", "--ompl-one", query, variant, str(seed), str(budget),
               tr]
        try:
            p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=budget + 120)
            line = next((ln for ln in reversed(p.stdout.splitlines()) if ln.startswith("RESULT ")), None)
            runs.append(json.loads(line[7:]) if line else {"status": "crashed", "stderr": p.stderr[-1000:]})
        except subprocess.TimeoutExpired:
            runs.append({"status": "killed"})
    ok = [r for r in runs if r.get("status") == "found"]
    return {"variant": variant, "config": "atlas_rrtconnect", "goal": "winding" if tr else "raw",
            "seeds": seeds, "budget": budget,
            "found_verified": len(ok), "runs": len(runs),
            "seconds_median": statistics.median(r["seconds"] for r in ok) if ok else None,
            "charts_median": statistics.median(r["charts"] for r in ok) if ok else None,
            "length_median": statistics.median(r["length"] for r in ok) if ok else None,
            "statuses": sorted({r.get("status") for r in runs})}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.derivatives", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one timed run each, 2 OMPL seeds of 5 s, no Fig. 12")
    ap.add_argument("--repeats", type=int, help="timed sf.plan runs per variant (default 3, quick 1)")
    ap.add_argument("--only", nargs="+", choices=QUERIES)
    ap.add_argument("--no-ompl", action="store_true")
    ap.add_argument("--seeds", type=int, help="OMPL seeds (default 5, quick 2)")
    ap.add_argument("--budget", type=float, help="OMPL time budget per run in s (default 10, quick 5)")
    ap.add_argument("--ompl-one", nargs=5, metavar=("QUERY", "VARIANT", "SEED", "BUDGET", "TURNS"),
                    help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.ompl_one:
        query, variant, seed, budget, turns = a.ompl_one
        res = ompl_one(query, variant, int(seed), float(budget), turns)
        sys.stdout.write("\nRESULT " + json.dumps(res) + "\n")
        sys.stdout.flush()
        os._exit(0)  # nanobind reports leaked instances at interpreter exit; skip the teardown
    repeats = a.repeats or (1 if a.quick else 3)
    seeds = a.seeds or (2 if a.quick else 5)
    budget = a.budget or (5.0 if a.quick else 10.0)
    queries = a.only or (QUERIES[:2] if a.quick else QUERIES)
    ompl_note = None
    if not a.no_ompl:
        try:
            import ompl  # noqa: F401
        except ImportError as exc:
            ompl_note = f"ompl is not importable ({exc}); pip install -e '.[bench]'. OMPL not run."
            print(ompl_note, flush=True)
    else:
        ompl_note = "OMPL not run (--no-ompl)"
    out = {"machine": machine(), "mode": "quick" if a.quick else "full", "repeats": repeats,
           "command": "python -m benchmarks.derivatives " + " ".join(argv if argv is not None else sys.argv[1:]),
           "ompl_note": ompl_note, "queries": {}}
    t_all = time.perf_counter()
    for query in queries:
        rows = measure(query, repeats)
        for row in rows:
            print(f"[{query}] {row['variant']:10s} {row['status']} {row['charts']} charts {row['cpu_seconds_median']:.4f} s "
                  f"({row['us_per_chart']:.0f} us/chart, process time) build {row['build_seconds']:.2f} s length "
                  f"{row['length'] if row['length'] is None else round(row['length'], 4)} check {row['check_ok']}",
                  flush=True)
        base = next(r for r in rows if r["variant"] == "hand-fused")
        for r in rows:
            r["per_chart_vs_hand_fused"] = r["us_per_chart"] / base["us_per_chart"]
            r["time_vs_hand_fused"] = r["cpu_seconds_median"] / base["cpu_seconds_median"]
            r["target"] = TARGETS.get(r["variant"])
        entry = {"rows": rows, "ompl": []}
        if ompl_note is None and query != "rrr_mode_change":
            for variant in OMPL_VARIANTS:
                o = ompl_runs(query, variant, seeds, budget, base.get("goal_turns"))
                entry["ompl"].append(o)
                print(f"[{query}] OMPL atlas_rrtconnect on {variant}: {o['found_verified']}/{o['runs']} verified, "
                      f"median {o['seconds_median']} s, charts {o['charts_median']}", flush=True)
        out["queries"][query] = entry
    out["total_seconds"] = time.perf_counter() - t_all
    RESULTS.mkdir(parents=True, exist_ok=True)
    name = "derivatives-quick.json" if a.quick else "derivatives.json"
    (RESULTS / name).write_text(json.dumps(out, indent=1))
    print(f"wrote {RESULTS / name}", flush=True)
    if not a.quick and (RESULTS / "queries.json").exists():
        from . import report

        report.write(DOC, RESULTS)
        print(f"wrote {DOC}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
