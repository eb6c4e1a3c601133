"""The paper's Sec. IV-A example (Figs. 7, 8): plan with and without singularity avoidance.

Run from the repository root: ``python examples/plan_sinusoid.py [out_dir]``.  Writes
``sinusoid.html`` (the path on the surface, with the atlas's chart centers) and prints the
statuses, chart counts, lengths and an independent check of det(Phi_y) along each path.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import sfplanner as sf
from sfplanner.paper import SINUSOID_QUERY, sinusoid


def main(out: Path) -> None:
    mech = sinusoid()
    q = dict(SINUSOID_QUERY)
    q_s, q_g = q.pop("q_start"), q.pop("q_goal")
    avoid = sf.plan(mech, q_s, q_g, **q)
    free = sf.plan(mech, q_s, q_g, r=q["r"], epsilon=q["epsilon"], avoid_singularities=False)
    for label, res in (("avoiding singularities", avoid), ("neglecting them", free)):
        check = sf.verify_path(mech, res.path, b_max=q["b_max"])
        print(f"{label:>24}: {res.status}, {res.n_charts} charts, {res.seconds:.2f} s, length {res.length:.3f};"
              f" det(Phi_y) in [{check['det_min']:+.3f}, {check['det_max']:+.3f}],"
              f" sign constant: {check['sign_constant']}")
    # the atlas of the whole singularity-free component, then a second query on it
    atlas = sf.build_atlas(mech, q_s, b_max=q["b_max"], r=q["r"], epsilon=q["epsilon"])
    goal2 = np.array([0.5 * np.cos(0.25 * (3.6 ** 2 + 2.0 ** 2)), -3.6, -2.0])
    again = atlas.plan(q_s, goal2)
    print(f"exhaustive atlas: {len(atlas)} charts ({atlas.status}); second query {again.status} "
          f"in {again.seconds:.3f} s without growing it")
    out.mkdir(parents=True, exist_ok=True)
    sf.export_html(mech, avoid, out / "sinusoid.html", coords=("q2", "q3", "q1"))
    print(f"wrote {out / 'sinusoid.html'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out"))
