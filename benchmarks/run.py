"""One command for the whole benchmark (issue 5): ``python -m benchmarks.run [--quick]``.

Runs, in this process tree on this machine: sfplanner (A*) and OMPL's constrained
planners (one subprocess per OMPL run, seeds 1..N, a time budget each) on every query of
:mod:`benchmarks.problems`, checks every returned path independently, profiles sf.plan,
builds exhaustive atlases at decreasing r, and writes ``benchmarks/results/*.json`` and
``docs/benchmarks.md``.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
DOC = ROOT / "docs" / "benchmarks.md"


def machine() -> dict:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform(), "numpy": np.__version__,
            "date_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}
    try:
        import ompl  # noqa: F401
        from importlib.metadata import version

        info["ompl"] = version("ompl")
    except Exception:  # noqa: BLE001
        info["ompl"] = None
    try:
        info["git_commit"] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                            text=True, check=True).stdout.strip()
        # the run's own outputs (results JSON, the page) do not count: the code is what matters
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                                ":(exclude)benchmarks/results", ":(exclude)docs/benchmarks.md"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        info["git_dirty"] = bool(dirty)
    except Exception:  # noqa: BLE001
        info["git_commit"] = None
    try:
        info["load_average_at_start"] = list(os.getloadavg())
    except OSError:
        pass
    return info


def summarize(runs: list[dict]) -> dict:
    secs = [r["seconds"] for r in runs]
    ok = [r for r in runs if r["status"] == "found"]
    lengths = [r["length"] for r in ok if "length" in r]
    q_lengths = [r["q_length"] for r in ok if "q_length" in r]
    charts = [r["charts"] for r in runs if r.get("charts") is not None]
    out = {"runs": len(runs), "found_verified": len(ok),
           "statuses": {s: sum(1 for r in runs if r["status"] == s) for s in sorted({r["status"] for r in runs})},
           "seconds_median": statistics.median(secs) if secs else math.nan,
           "seconds_min": min(secs) if secs else math.nan, "seconds_max": max(secs) if secs else math.nan,
           "charts_median": statistics.median(charts) if charts else None}
    cpus = [r["cpu_seconds"] for r in runs if r.get("cpu_seconds") is not None]
    if cpus:
        out["cpu_seconds_median"] = statistics.median(cpus)
    if ok:
        okt = [r["seconds"] for r in ok]
        out["found_seconds_median"] = statistics.median(okt)
    if lengths:
        out["length_best"] = min(lengths)
        out["length_median"] = statistics.median(lengths)
    if q_lengths:
        out["q_length_best"] = min(q_lengths)
    return out


def ompl_run(query: str, config: str, goal: str, seed: int, budget: float, simplify: float, turns=None) -> dict:
    cmd = [sys.executable, "-m", "benchmarks.ompl_side", query, config, goal, str(seed), str(budget),
           "--simplify", str(simplify)]
    if turns is not None:
        cmd += ["--turns", ",".join(str(int(t)) for t in turns)]
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    base = {"planner": "ompl", "config": config, "goal": goal, "seed": seed, "budget": budget}
    try:
        p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=budget + simplify + 120)
    except subprocess.TimeoutExpired:
        return {**base, "status": "killed", "seconds": budget + simplify + 120, "charts": None}
    for line in reversed(p.stdout.splitlines()):
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    return {**base, "status": "crashed", "seconds": math.nan, "charts": None,
            "stderr": p.stderr[-2000:], "returncode": p.returncode}


def warm_up(names: set[str]) -> None:
    """One untimed plan per mechanism, at the query's own parameters, so that every compiled
    kernel (numba) is loaded, or compiled on a fresh cache, before anything is timed: the
    neighbour index compiles its tree kernels only once the atlas passes its buffer."""
    import sfplanner as sf

    from . import problems

    for name in ("sinusoid", "rrr_fixed"):
        if not any(n.endswith(name.split("_")[0]) or n.startswith(name.split("_")[0]) for n in names):
            continue
        q = problems.get([name])[0]
        sf.plan(q.make_mechanism(), q.q_start, q.q_goal, **q.plan_kwargs())


def run_queries(args, queries) -> dict:
    from . import sf_side
    from .ompl_side import CONFIGS

    out = {}
    for q in queries:
        print(f"[{q.name}] sfplanner x{args.repeats}", flush=True)
        sf_runs = sf_side.run(q, args.repeats)
        s0 = sf_runs[0]
        print(f"  {s0['status']} {s0['charts']} charts {statistics.median(r['seconds'] for r in sf_runs):.3f} s"
              + (f" length {s0['length']:.3f} check {s0['check']['ok']}" if "check" in s0 else ""), flush=True)
        entry = {"query": {"name": q.name, "title": q.title, "expect": q.expect, "b_max": q.b_max, "r": q.r,
                           "epsilon": q.epsilon, "fixed": q.fixed, "q_start": q.q_start.tolist(),
                           "q_goal": q.q_goal.tolist(), "paper_time": q.paper},
                 "sfplanner": {"runs": sf_runs, "summary": summarize(sf_runs)}, "ompl": []}
        if not args.no_ompl:
            goals = [(g, None) for g in q.ompl_goals]
            turns = s0.get("goal_turns")
            if turns is not None and any(turns):
                man = q.manifold()
                x_s, x_g = q.endpoints(man)
                from .problems import nearest_copy

                near = np.round((nearest_copy(man, x_s, x_g) - x_g)[: man.nq] / (2 * math.pi)).astype(int)
                if list(near) != list(turns) or "nearest" not in q.ompl_goals:
                    goals.append(("winding", turns))
            for config in CONFIGS:
                for goal, tr in goals:
                    runs = [ompl_run(q.name, config, goal, seed, args.budget, args.simplify, tr)
                            for seed in range(1, args.seeds + 1)]
                    summ = summarize(runs)
                    entry["ompl"].append({"config": config, "goal": goal, "goal_turns": tr, "seeds": args.seeds,
                                          "budget": args.budget, "simplify_budget": args.simplify,
                                          "runs": runs, "summary": summ})
                    print(f"  ompl {config:17s} {goal:8s} {summ['found_verified']}/{summ['runs']} verified, "
                          f"median {summ['seconds_median']:.3f} s" +
                          (f", best length {summ['length_best']:.3f}" if "length_best" in summ else ""), flush=True)
        out[q.name] = entry
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer seeds, smaller budgets and atlases (smoke run)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="only these queries (sinusoid, rrr_fixed, "
                    "rrr_mode_change, nopath_sinusoid, nopath_rrr); the profile and scaling keep to them too")
    ap.add_argument("--seeds", type=int, help="OMPL seeds per configuration (default 10, quick 2)")
    ap.add_argument("--budget", type=float, help="OMPL time budget per run in s (default 10, quick 2)")
    ap.add_argument("--simplify", type=float, help="OMPL simplification budget in s (default 1, quick 0.5)")
    ap.add_argument("--repeats", type=int, help="sfplanner runs per query (default 3, quick 1)")
    ap.add_argument("--no-queries", action="store_true", help="skip the queries (keep their JSON); "
                    "only the profile and/or scaling")
    ap.add_argument("--no-ompl", action="store_true")
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--no-scaling", action="store_true")
    ap.add_argument("--no-mechanisms", action="store_true", help="skip the mechanism cost table "
                    "(benchmarks.mechanism_cost: load, Phi, J, H per row for the URDF model suite, ~10 s)")
    ap.add_argument("--smoke", action="store_true", help="smallest scaling atlas only, no warm-up (used by the test)")
    ap.add_argument("--out", type=Path, default=RESULTS, help="directory for the JSON results")
    ap.add_argument("--doc", type=Path, default=None, help="Markdown report (default docs/benchmarks.md "
                    "when --out is the default directory)")
    args = ap.parse_args(argv)
    args.seeds = args.seeds or (2 if args.quick else 10)
    args.budget = args.budget or (2.0 if args.quick else 10.0)
    args.simplify = args.simplify or (0.5 if args.quick else 1.0)
    args.repeats = args.repeats or (1 if args.quick else 3)
    if args.no_ompl is False:
        try:
            import ompl  # noqa: F401
        except ImportError:
            print("ompl is not installed (pip install -e '.[bench]'); running sfplanner only", flush=True)
            args.no_ompl = True

    from . import problems, profile_split, scaling

    queries = problems.get(args.only)
    tag = "-quick" if args.quick else ""
    args.out.mkdir(parents=True, exist_ok=True)
    meta = {"machine": machine(), "mode": "quick" if args.quick else "full",
            "command": "python -m benchmarks.run " + " ".join(argv if argv is not None else sys.argv[1:]),
            "ompl": None if args.no_ompl else {"configs": ["atlas_rrtconnect", "atlas_prm", "tb_rrtconnect"],
                                               "seeds": list(range(1, args.seeds + 1)), "budget_s": args.budget,
                                               "simplify_budget_s": args.simplify},
            "sfplanner_repeats": args.repeats}
    t_all = time.perf_counter()
    written = []
    if not args.smoke:
        warm_up({q.name for q in queries})
    if not args.no_queries:
        res = {"meta": meta, "queries": run_queries(args, queries)}
        path = args.out / f"queries{tag}.json"
        path.write_text(json.dumps(res, indent=1, default=float))
        written.append(path)

    if not args.no_profile:
        prof = {"meta": meta, "profiles": []}
        targets = [q for q in queries if q.expect == "found" and not (args.quick and q.name == "rrr_mode_change")]
        if targets and targets[0].name == "sinusoid":
            targets.insert(1, problems.sinusoid_separate_query())
        names = [q.name for q in targets]
        if "rrr_fixed" in names:
            targets.insert(names.index("rrr_fixed") + 1, problems.pinocchio_fixed_query())
        for q in targets:
            print(f"[profile] {q.name}", flush=True)
            prof["profiles"].append(profile_split.profile_query(q, repeats=1 if args.quick else 3))
        path = args.out / f"profile{tag}.json"
        path.write_text(json.dumps(prof, indent=1))
        written.append(path)

    if not args.no_scaling:
        plan = scaling.SMOKE if args.smoke else scaling.QUICK if args.quick else scaling.FULL
        names = {q.name for q in queries}
        plan = {k: v for k, v in plan.items() if k in names}
        if plan:
            print("[scaling]", flush=True)
            rows = scaling.run(plan, memory=True)
            sc = {"meta": meta, "rows": rows, "ratios": scaling.ratios(rows)}
            path = args.out / f"scaling{tag}.json"
            path.write_text(json.dumps(sc, indent=1))
            written.append(path)

    if not (args.no_mechanisms or args.smoke):
        from . import mechanism_cost

        print("[mechanisms]", flush=True)
        mc = {"meta": meta, "repeats": 50 if args.quick else 200,
              "command": "python -m benchmarks.mechanism_cost --repeats " + ("50" if args.quick else "200")}
        mc["rows"] = mechanism_cost.run(mc["repeats"])
        path = args.out / f"mechanisms{tag}.json"
        path.write_text(json.dumps(mc, indent=1))
        written.append(path)

    meta["total_seconds"] = time.perf_counter() - t_all
    # OMPL runs are subprocesses that import the working tree when they start: say so if it moved
    end = machine()
    if (end.get("git_commit"), end.get("git_dirty")) != (meta["machine"].get("git_commit"), meta["machine"].get("git_dirty")):
        meta["git_at_end"] = {"commit": end.get("git_commit"), "dirty": end.get("git_dirty")}
    for path in written:  # record the run's total time in each of its files
        d = json.loads(path.read_text())
        d["meta"]["total_seconds"] = meta["total_seconds"]
        path.write_text(json.dumps(d, indent=1, default=float))
    doc = args.doc if args.doc is not None else (DOC if args.out.resolve() == RESULTS.resolve() else None)
    if doc is not None:
        from . import report

        report.write(doc, args.out, tag)
        written.append(doc)
    print("wrote " + ", ".join(str(p) for p in written), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
