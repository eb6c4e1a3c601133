"""sf.sweep: wall time of one sweep run sequentially and with 2 worker processes, in one run.

    python -m benchmarks.sweep [--workers 2] [--quick] [--out DIR]

The sweep: the paper's two 3-RRR queries (Figs. 11 and 12, eq. 13 as
``threerrr.paper_mechanism``) at b_max 2.5, 3.333, 4, 6 and r 0.25, 0.2 (16 cases; ``--quick``:
Fig. 11 at two b_max, 2 cases).  It runs sequentially (in this process, after one untimed plan
that loads the kernels), then with the "processes" scheduler and, when dask is installed, the
"dask" scheduler, each with ``--workers`` workers; the ratios are sequential / parallel wall time of
the same run, and every parallel run's rows are checked to be the sequential run's (statuses,
lengths, chart counts, max |b|).  Writes ``benchmarks/results/sweep.json`` (``sweep-quick.json``).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from .run import RESULTS, machine

COMPARED = ("status", "length", "n_charts", "max_abs_b", "n_points", "seed")


def cases(quick: bool) -> list[dict]:
    import sfplanner as sf
    from sfplanner.mechanism import threerrr

    mech = threerrr.paper_mechanism()
    out = []
    names = ["3rrr-fixed-orientation"] if quick else ["3rrr-fixed-orientation", "3rrr-mode-change"]
    for name in names:
        q = sf.paper.QUERIES[name]
        qs, qg = q.configurations(mech)
        query = {"q_start": qs.tolist(), "q_goal": qg.tolist(), "label": name}
        opts = {k: v for k, v in q.options.items() if k not in ("b_max", "r")}
        grid = sf.sweep_grid(queries=[query], b_max=[3.333, 6.0] if quick else [2.5, 3.333, 4.0, 6.0],
                             r=[0.3] if quick else [0.25, 0.2], **{k: [v] for k, v in opts.items()})
        out += grid
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.sweep", description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="2 cases (a smoke run)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    import sfplanner as sf
    from sfplanner.mechanism import threerrr
    from sfplanner.sweep import have_dask

    todo = cases(args.quick)
    mech = threerrr.paper_mechanism()
    sf.plan(mech, todo[0]["q_start"], todo[0]["q_goal"], b_max=3.333, r=0.3, fixed={"theta": 0.0})  # kernels loaded
    runs = {}
    load = os.getloadavg()
    seq = sf.sweep(threerrr.paper_mechanism, todo, scheduler="sequential")
    runs["sequential"] = seq
    schedulers = ["processes"] + (["dask"] if have_dask() else [])
    for name in schedulers:
        runs[name] = sf.sweep(threerrr.paper_mechanism, todo, scheduler=name, workers=args.workers)
    out: dict = {"machine": machine(), "load_average_before": list(load), "load_average_after": list(os.getloadavg()),
                 "note": "load_average: other jobs on the machine; with load > cores the workers share the cores",
                 "workers": args.workers, "cases": len(todo), "counts": seq.counts(),
                 "sum_case_seconds_sequential": float(seq.seconds.sum() + seq.mechanism_seconds.sum()), "runs": {}}
    for name, res in runs.items():
        same = all(np.array_equal(getattr(res, c), getattr(seq, c), equal_nan=c in ("length", "max_abs_b"))
                   for c in COMPARED)
        row = {"wall_seconds": res.wall_seconds, "workers": res.workers, "processes_used": len(set(res.pids)),
               "ratio_sequential_over_this": seq.wall_seconds / res.wall_seconds, "same_rows_as_sequential": same,
               "first_mechanism_seconds": float(res.mechanism_seconds.max()),
               "sum_case_seconds": float(res.seconds.sum()), "sum_case_cpu_seconds": float(res.cpu_seconds.sum())}
        out["runs"][name] = row
        print(f"{name:>10}: {res.wall_seconds:6.2f} s wall, {row['processes_used']} process(es), "
              f"sequential/this {row['ratio_sequential_over_this']:.2f}, same rows {same}, "
              f"sum of case times {row['sum_case_seconds']:.2f} s wall, {row['sum_case_cpu_seconds']:.2f} s CPU",
              flush=True)
        if not same:
            print(f"  rows differ from the sequential run: {res.status_names} vs {seq.status_names}", file=sys.stderr)
    print(seq.table())
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / ("sweep-quick.json" if args.quick else "sweep.json")
    path.write_text(json.dumps(out, indent=1))
    print(f"written to {path} ({time.strftime('%H:%M:%S')})")
    return 0 if all(r["same_rows_as_sequential"] for r in out["runs"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
