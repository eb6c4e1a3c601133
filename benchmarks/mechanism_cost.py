"""Load time and the cost of Phi, Phi_q and the second derivatives for the URDF model suite,
per call and per row of Phi, as ratios against the 3-RRR measured in the same run (issue 12).

    python -m benchmarks.mechanism_cost [--repeats N]

Prints one line per mechanism: load seconds (first load in this process includes the kernels'
compilation for the first one; the second load is shown), microseconds per evaluate(q, order)
for order 0, 1, 2, the same per row, and the per-row ratio to the 3-RRR.
"""
from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import sfplanner as sf

URDF = Path(__file__).resolve().parent.parent / "urdf"
MODELS = ("3rrr", "fivebar_pose", "agile_eye", "cassie_leg", "delta_rods", "stewart")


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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args(argv)
    rows = [measure(n, args.repeats) for n in MODELS]
    ref = rows[0]
    print(f"{'mechanism':14s} {'nq':>3s} {'ne':>3s} {'load s':>7s}  {'us phi':>8s} {'us J':>8s} {'us H':>9s}"
          f"  {'per row: phi / J / H (x 3-RRR)':>34s}")
    for r in rows:
        per = [r[f"us{o}"] / r["ne"] for o in (0, 1, 2)]
        rat = [p / (ref[f"us{o}"] / ref["ne"]) for o, p in enumerate(per)]
        print(f"{r['name']:14s} {r['nq']:3d} {r['ne']:3d} {r['load_s']:7.3f}  {r['us0']:8.1f} {r['us1']:8.1f} "
              f"{r['us2']:9.1f}  {per[0]:6.1f} / {per[1]:6.1f} / {per[2]:7.1f} ({rat[0]:.1f} / {rat[1]:.1f} / "
              f"{rat[2]:.1f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
