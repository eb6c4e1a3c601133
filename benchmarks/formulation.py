"""Why the authors' C opens about half the charts on the sinusoid: the scale of b.

    python -m benchmarks.formulation [--repeats 3]

The authors' sinusoid input (CuikSuite's SingFree example, read for its facts) writes the
singularity equation with b scaled to [-1, 1]: ``12 det(Phi_y) b' = 1``, ``|b'| <= 1``.  That is
the same clearance as ``|b| <= 12`` but a different metric on x = [q, b]: b moves 12x less for
the same change of det, so charts of radius r reach farther across the clearance.  sfplanner
plans that formulation with ``b_scale=12`` (x = [q, b / 12]), and identically once Phi is
multiplied by 12 (which multiplies det(Phi_y) by 12, n_y = 1): this script runs the paper's query
the three ways, same r and epsilon, in one run, and checks
that every path keeps |det(Phi_y)| >= 1/12 of the *unscaled* Phi along a dense resampling.
Writes ``benchmarks/results/formulation.json``; ``python -m benchmarks.report`` adds the table.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np

import sfplanner as sf
from sfplanner.paper import OMEGA, SIGMA, SINUSOID_QUERY, sinusoid

from .run import RESULTS, machine, warm_up


def scaled_sinusoid(k: float) -> sf.ImplicitMechanism:
    """The sinusoid with Phi (and so det(Phi_y)) multiplied by k."""
    base = sinusoid(SIGMA, OMEGA)
    return sf.ImplicitMechanism(lambda q: k * base.phi(q), ["q1", "q2"], base.lower, base.upper,
                                jacobian=lambda q: k * base.jacobian(q), hessian=lambda q: k * base.hessian(q),
                                names=list(base.names))


def _min_abs_det(path: np.ndarray) -> float:
    """min |det(Phi_y)| of the unscaled sinusoid along the path, resampled 4x (det = dPhi/dq3)."""
    base = sinusoid(SIGMA, OMEGA)
    t = np.linspace(0.0, 1.0, 4 * len(path))
    s = np.linspace(0.0, 1.0, len(path))
    dense = np.column_stack([np.interp(t, s, path[:, k]) for k in range(path.shape[1])])
    return float(min(abs(base.jacobian(q)[0, 2]) for q in dense))


def _every_query(repeats: int) -> list[dict]:
    """Every benchmark query at b_scale = 1 (the paper's metric) and b_scale = b_max, through
    :func:`benchmarks.sf_side.run` (the same timing and independent check as the main table)."""
    from . import sf_side
    from .problems import all_queries

    out = []
    for q in all_queries():
        for bs in (1.0, q.b_max):
            runs = sf_side.run(q, repeats, b_scale=bs)
            last = runs[-1]
            row = {"query": q.name, "b_scale": bs, "status": last["status"], "charts": last["charts"],
                   "seconds_median": statistics.median(r["seconds"] for r in runs)}
            if "check" in last:
                row["q_length"] = last["q_length"]
                row["check"] = bool(last["check"]["ok"])
                row["max_abs_b"] = float(last["check"]["max_abs_b"])
            out.append(row)
            print(f"{q.name} b_scale {bs:g}: {row['status']} {row['charts']} charts {row['seconds_median']:.3f} s"
                  + (f" q-length {row['q_length']:.3f} check {row['check']}" if "check" in last else ""), flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.formulation", description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    Q = SINUSOID_QUERY
    b_max = float(Q["b_max"])
    warm_up({"sinusoid"})
    rows = []
    for label, k, bm, bs in (("paper: det b - 1 = 0, abs(b) <= 12", 1.0, b_max, 1.0),
                             ("authors' file, as b_scale = 12: x = [q, b / 12], abs(b) <= 12", 1.0, b_max, b_max),
                             ("authors' file, as Phi x 12: 12 det b' - 1 = 0, abs(b') <= 1", b_max, 1.0, 1.0)):
        # the paper's sinusoid (fused evaluate) where Phi is not scaled; the scaled one is three functions
        mech = sinusoid(SIGMA, OMEGA) if k == 1.0 else scaled_sinusoid(k)
        times, res = [], None
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            res = sf.plan(mech, Q["q_start"], Q["q_goal"], b_max=bm, r=Q["r"], epsilon=Q["epsilon"],
                          snap_tol=k * 1e-2, b_scale=bs)
            times.append(time.perf_counter() - t0)
        row = {"formulation": label, "phi_scale": k, "b_max": bm, "b_scale": bs, "status": res.status,
               "charts": res.n_charts, "seconds_median": statistics.median(times)}
        if res.found:
            q_path = np.asarray(res.path)
            row["q_length"] = float(np.sum(np.linalg.norm(np.diff(q_path, axis=0), axis=1)))
            row["min_abs_det_unscaled"] = _min_abs_det(q_path)
        rows.append(row)
        print(f"{label}: {row['status']} {row['charts']} charts {row['seconds_median']:.3f} s"
              + (f" q-length {row['q_length']:.3f} min|det| {row['min_abs_det_unscaled']:.4f}" if res.found else ""),
              flush=True)
    queries = _every_query(args.repeats)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "formulation.json").write_text(json.dumps({"machine": machine(), "repeats": args.repeats,
                                                          "rows": rows, "queries": queries}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
