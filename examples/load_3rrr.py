"""The paper's 3-RRR (Bohigas et al. 2013, Sec. IV-B): load urdf/3rrr.yaml and solve Figs. 11 and 12.

    python examples/load_3rrr.py            # Fig. 11 (constant orientation) and Fig. 12 (full query)
    python examples/load_3rrr.py --paper    # the same on eq. (13) written as an ImplicitMechanism
"""
from __future__ import annotations

import math
import sys

from _common import URDF, describe, report

import sfplanner as sf
from sfplanner.mechanism import threerrr


def main() -> None:
    mech = threerrr.paper_mechanism() if "--paper" in sys.argv else sf.load_mechanism(URDF / "3rrr.yaml")
    if isinstance(mech, sf.Mechanism):
        describe(mech)
    b_max = 3.333
    print("Fig. 11: theta = 0, p = [0.4, -0.6] -> [1.4, 1.5], mode (+,+,+)")
    qs = threerrr.configuration_from_pose(0.4, -0.6, 0.0, "+++", mech)
    qg = threerrr.configuration_from_pose(1.4, 1.5, 0.0, "+++", mech)
    report(sf.plan(mech, qs, qg, b_max=b_max, r=0.2, epsilon=0.25, fixed={"theta": 0.0}))
    print("Fig. 12: p = [-0.3, -0.9], theta 0, (+,-,-) -> p = [0.5, 1.9], theta -pi/2, (-,+,-)")
    qs = threerrr.configuration_from_pose(-0.3, -0.9, 0.0, "+--", mech)
    qg = threerrr.configuration_from_pose(0.5, 1.9, -math.pi / 2, "-+-", mech)
    res = sf.plan(mech, qs, qg, b_max=b_max, r=0.3, epsilon=0.25)
    report(res)
    if res.status == "found":
        modes = []
        for q in res.path:
            m = threerrr.working_mode(q, mech)
            if not modes or modes[-1] != m:
                modes.append(m)
        print("  working modes along the path:", " -> ".join("(" + ",".join("+" if s > 0 else "-" for s in m) + ")"
                                                           for m in modes))


if __name__ == "__main__":
    main()
