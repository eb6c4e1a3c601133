"""Shared bits of the mechanism examples: run from a clone without installing it."""
from __future__ import annotations

import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
URDF = REPO / "urdf"
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))


def describe(mech) -> None:
    print(mech)
    print("  coordinates:", ", ".join(mech.names))
    print("  actuated   :", [mech.names[i] for i in mech.actuated])
    print("  loop rows  :", list(mech.rows), "| dropped as redundant:", list(mech.redundant_rows))
    print("  periodic   :", [mech.names[i] for i in mech.periodic])


def report(res) -> None:
    print(f"  plan: {res.status} in {res.seconds:.2f} s, {res.n_charts} charts, {len(res.path)} path points")
    if res.status == "found":
        print(f"  |b| along the path: [{abs(res.b).min():.4g}, {abs(res.b).max():.4g}]")
