"""sfplanner's A* against its weighted variant on the benchmark queries, in one run.

    python -m benchmarks.weighted [--weights 1 1.5 2] [--repeats 3] [--only NAME ...]

The paper's A* (weight 1) is the baseline of the same run; every path goes through the same
independent check as in :mod:`benchmarks.run`.  Writes ``benchmarks/results/weighted.json``;
``python -m benchmarks.report`` adds its table to docs/benchmarks.md.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys

from . import problems, sf_side
from .run import RESULTS, machine, warm_up


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.weighted", description=__doc__.splitlines()[0])
    ap.add_argument("--weights", type=float, nargs="+", default=[1.0, 1.5, 2.0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", nargs="+")
    args = ap.parse_args(argv)
    queries = problems.get(args.only)
    warm_up({q.name for q in queries})
    out = {"machine": machine(), "weights": args.weights, "repeats": args.repeats, "queries": {}}
    for q in queries:
        rows = []
        for w in args.weights:
            runs = sf_side.run(q, args.repeats, heuristic_weight=w)
            first = runs[0]
            row = {"weight": w, "status": first["status"], "charts": first["charts"],
                   "seconds_median": statistics.median(r["seconds"] for r in runs),
                   "cpu_seconds_median": statistics.median(r["cpu_seconds"] for r in runs),
                   "length": first.get("length"), "check_ok": first.get("check", {}).get("ok")}
            rows.append(row)
            print(f"[{q.name}] w={w:g}: {row['status']} {row['charts']} charts {row['seconds_median']:.3f} s"
                  + (f" length {row['length']:.3f} check {row['check_ok']}" if row["length"] else ""), flush=True)
        out["queries"][q.name] = rows
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "weighted.json").write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
