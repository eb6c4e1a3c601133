"""Load time and the cost of Phi, Phi_q and the second derivatives for the URDF model suite,
per call and per row of Phi, as ratios against the 3-RRR measured in the same run (issue 12).

    python -m benchmarks.mechanism_cost [--repeats N] [--json PATH]

Prints one line per mechanism: load seconds (first load in this process includes the kernels'
compilation for the first one; the second load is shown), microseconds per evaluate(q, order)
for order 0, 1, 2 at home (best of 3 rounds of N calls), the same per row, and the per-row
ratio to the 3-RRR.  ``stewart_ball``/``delta_ball`` are the models with ball joints (quaternion
coordinates, derivatives lifted from Pinocchio's tangent space).  ``python -m benchmarks.run``
runs it (``--no-mechanisms`` skips it) into ``benchmarks/results/mechanisms*.json`` and its
report shows :func:`section`.
"""
from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import sfplanner as sf

URDF = Path(__file__).resolve().parent.parent / "urdf"
MODELS = ("3rrr", "fivebar_pose", "agile_eye", "cassie_leg", "delta_rods", "stewart", "delta_ball", "stewart_ball")
HEADER = (f"{'mechanism':14s} {'nq':>3s} {'ne':>3s} {'load s':>7s}  {'us phi':>8s} {'us J':>8s} {'us H':>9s}"
          f"  {'per row: phi / J / H (x 3-RRR)':>34s}")


def _time(fn, repeats: int) -> float:
    fn()
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - t) / repeats)
    return best


def measure(name: str, repeats: int) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sf.load_mechanism(URDF / f"{name}.yaml")
        t = time.perf_counter()
        mech = sf.load_mechanism(URDF / f"{name}.yaml")
        load = time.perf_counter() - t
    q = mech.home
    out = {"name": name, "nq": mech.nq, "ne": mech.ne, "load_s": load}
    for order in (0, 1, 2):
        out[f"us{order}"] = 1e6 * _time(lambda: mech.evaluate(q, order), repeats)
    return out


def run(repeats: int = 200) -> list[dict]:
    """One row per model of MODELS (the first, the 3-RRR, is the baseline): :func:`measure` plus
    ``us_per_row`` and ``ratio_per_row`` (to the 3-RRR) for orders 0, 1, 2."""
    rows = [measure(n, repeats) for n in MODELS]
    ref = rows[0]
    for r in rows:
        r["us_per_row"] = [r[f"us{o}"] / r["ne"] for o in (0, 1, 2)]
        r["ratio_per_row"] = [p / (ref[f"us{o}"] / ref["ne"]) for o, p in enumerate(r["us_per_row"])]
    return rows


def line(r: dict) -> str:
    per, rat = r["us_per_row"], r["ratio_per_row"]
    return (f"{r['name']:14s} {r['nq']:3d} {r['ne']:3d} {r['load_s']:7.3f}  {r['us0']:8.1f} {r['us1']:8.1f} "
            f"{r['us2']:9.1f}  {per[0]:6.1f} / {per[1]:6.1f} / {per[2]:7.1f} ({rat[0]:.1f} / {rat[1]:.1f} / "
            f"{rat[2]:.1f})")


def section(data: dict) -> list[str]:
    """The report's Markdown section for the JSON written by ``--json`` (or benchmarks.run)."""
    L = ["## Mechanism cost: load, Phi, Phi_q and Hessian per row (URDF model suite, one run)", "",
         f"`{data.get('command', 'python -m benchmarks.mechanism_cost')}`; microseconds per `evaluate(q, order)` at "
         f"home, best of 3 rounds of {data['repeats']} calls; per row = per call / ne; the ratio is to the 3-RRR "
         "in the same run. `stewart_ball` (6-UPS with real universal and ball joints) and `delta_ball` (ball-jointed "
         "rods, free platform) have quaternion coordinates.", "",
         "| mechanism | nq | ne | load s | us phi | us J | us H | per row phi / J / H | x 3-RRR per row |",
         "|---|---|---|---|---|---|---|---|---|"]
    for r in data["rows"]:
        per, rat = r["us_per_row"], r["ratio_per_row"]
        L.append(f"| {r['name']} | {r['nq']} | {r['ne']} | {r['load_s']:.3f} | {r['us0']:.1f} | {r['us1']:.1f} | "
                 f"{r['us2']:.1f} | {per[0]:.1f} / {per[1]:.1f} / {per[2]:.1f} | {rat[0]:.1f} / {rat[1]:.1f} / "
                 f"{rat[2]:.1f} |")
    return L + [""]


def main(argv=None) -> int:
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--json", type=Path, help="also write the rows to this JSON file")
    args = ap.parse_args(argv)
    rows = run(args.repeats)
    print(HEADER)
    for r in rows:
        print(line(r))
    if args.json:
        args.json.write_text(json.dumps({"repeats": args.repeats, "rows": rows,
                                         "command": "python -m benchmarks.mechanism_cost " + " ".join(
                                             argv if argv is not None else [])}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
