"""Cost of collision checking (YAML ``collisions:``): microseconds per ``mech.clearance(q)`` call and per
checked pair, against ``mech.evaluate(q, 1)`` (Phi and Phi_q) of the same mechanism in the same run.

    python -m benchmarks.collisions [--repeats N]

Rows: urdf/fivebar_obstacle.yaml as shipped (7 pairs: 3 link-link, 4 link-post), and the same five-bar
with 4 and 16 more obstacles (spheres beside the workspace; each adds 4 link-obstacle pairs) to show the
cost per pair.  Timed at 20 configurations on M (the motors on a grid, assembled), best of 3 rounds.
Then the A* on the query of examples/queries/fivebar_obstacle_left/right.yaml with and without the
section (urdf/fivebar.yaml: same URDF and loops; the straight path is free there, so the atlases differ):
seconds per chart, best of 3 plans, and the ratio.
"""
from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import sfplanner as sf

URDF = Path(__file__).resolve().parent.parent / "urdf"


def _time(fn, qs, repeats: int) -> float:
    for q in qs:
        fn(q)
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(repeats):
            for q in qs:
                fn(q)
        best = min(best, (time.perf_counter() - t) / (repeats * len(qs)))
    return best


def _mechanism(extra: int, tmp: Path):
    if extra == 0:
        path = URDF / "fivebar_obstacle.yaml"
    else:
        text = (URDF / "fivebar_obstacle.yaml").read_text().replace("urdf: fivebar.urdf", f"urdf: {URDF / 'fivebar.urdf'}")
        spheres = "".join(f"    - {{name: s{k}, sphere: {{radius: 0.05}}, xyz: [{-1.5 + 0.2 * k}, -1.0, 0.05]}}\n"
                          for k in range(extra))
        path = tmp / f"fivebar_{extra}.yaml"
        path.write_text(text + spheres)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sf.load_mechanism(path)


def run(repeats: int = 50) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for extra in (0, 4, 16):
            mech = _mechanism(extra, Path(tmp))
            qs = []
            for a1 in np.linspace(2.3, 2.6, 5):
                for a2 in np.linspace(1.2, 1.6, 4):
                    qs.append(mech.complete(fixed={"A1": a1, "A2": a2}, guess=mech.home))
            n_pairs = len(mech.collision_model.collisionPairs)
            us_c = 1e6 * _time(mech.clearance, qs, repeats)
            us_e = 1e6 * _time(lambda q: mech.evaluate(q, 1), qs, repeats)
            rows.append({"obstacles": 1 + extra, "pairs": n_pairs, "us_clearance": us_c, "us_per_pair": us_c / n_pairs,
                         "us_evaluate1": us_e, "ratio": us_c / us_e})
    return rows


def plan_rows() -> list[dict]:
    """A* seconds per chart on the left -> right query with collisions (fivebar_obstacle) and without
    (fivebar), best of 3 plans each (the first plan also warms the kernels)."""
    out = []
    for name in ("fivebar", "fivebar_obstacle"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mech = sf.load_mechanism(URDF / f"{name}.yaml")
        qs = mech.complete(fixed={"A1": 2.6165, "A2": 1.6831}, guess=[2.6165, -1.6333, 1.6831, 1.023])
        qg = mech.complete(fixed={"A1": 1.4585, "A2": 0.5251}, guess=[1.4585, -1.023, 0.5251, 1.6333])
        best = None
        for _ in range(4):
            res = sf.plan(mech, qs, qg, **mech.defaults)
            per = res.seconds / res.n_charts
            if best is None or per < best[0]:
                best = (per, res)
        assert best is not None
        per, res = best
        out.append({"mechanism": name, "status": res.status, "charts": res.n_charts, "length": res.length,
                    "s_per_chart": per})
    out[1]["ratio"] = out[1]["s_per_chart"] / out[0]["s_per_chart"]
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=50)
    args = ap.parse_args(argv)
    print(f"{'obstacles':>9s} {'pairs':>5s} {'us clearance':>12s} {'us/pair':>8s} {'us evaluate(q,1)':>16s} "
          f"{'clearance / evaluate':>20s}")
    for r in run(args.repeats):
        print(f"{r['obstacles']:9d} {r['pairs']:5d} {r['us_clearance']:12.1f} {r['us_per_pair']:8.2f} "
              f"{r['us_evaluate1']:16.1f} {r['ratio']:20.2f}")
    print()
    print(f"{'A* left -> right':18s} {'status':>7s} {'charts':>6s} {'length':>7s} {'ms/chart':>9s}")
    for r in plan_rows():
        print(f"{r['mechanism']:18s} {r['status']:>7s} {r['charts']:6d} {r['length']:7.3f} {1e3 * r['s_per_chart']:9.3f}"
              + (f"  ({r['ratio']:.2f}x without collisions)" if "ratio" in r else ""))


if __name__ == "__main__":
    main()
