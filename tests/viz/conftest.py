"""Fixtures of the viz tests: real mechanisms and plans from the engine (kept small and fast)."""
from __future__ import annotations

from pathlib import Path

import pytest

import sfplanner as sf

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def fivebar_plan():
    """urdf/fivebar.yaml and a short singularity-free path from its home configuration (~0.2 s)."""
    mech = sf.mechanism.load_mechanism(REPO / "urdf" / "fivebar.yaml")
    goal = mech.complete(fixed={"A1": 0.9, "A2": 1.2}, guess=mech.home)
    res = sf.plan(mech, mech.home, goal, **mech.defaults)
    assert res.status == "found", res.message
    return mech, res
