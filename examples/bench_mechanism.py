"""Per-evaluation cost of the mechanism layer (it bounds the planner's speed).

    python examples/bench_mechanism.py
"""
from __future__ import annotations

import timeit
import warnings

from _common import URDF

import sfplanner as sf
from sfplanner.mechanism import threerrr


def bench(label, mech, q, n=3000):
    rows = []
    for name, fn in (("phi", lambda: mech.phi(q)), ("jacobian", lambda: mech.jacobian(q)),
                     ("hessian", lambda: mech.hessian(q)), ("evaluate(0)", lambda: mech.evaluate(q, 0)),
                     ("evaluate(1)", lambda: mech.evaluate(q, 1)), ("evaluate(2)", lambda: mech.evaluate(q, 2))):
        t = min(timeit.repeat(fn, number=n, repeat=5)) / n
        rows.append(f"{name} {t * 1e6:6.1f} us")
    print(f"{label:28s} " + " | ".join(rows))


def main() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sf.MechanismWarning)
        mechs = {n: sf.load_mechanism(URDF / f"{n}.yaml")
                 for n in ("3rrr", "fivebar", "fourbar", "delta", "robotiq_2f85", "robotiq_2f85_right")}
    q = threerrr.configuration_from_pose(0.4, -0.6, 0.0, "+++", mechs["3rrr"])
    bench("3rrr (Pinocchio)", mechs["3rrr"], q)
    bench("3rrr (eq. 13, Implicit)", threerrr.paper_mechanism(), threerrr.to_paper(q, mechs["3rrr"]))
    for n, m in mechs.items():
        if n != "3rrr":
            bench(n, m, m.home)


if __name__ == "__main__":
    main()
