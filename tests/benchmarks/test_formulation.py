"""The scaled-b formulation of benchmarks.formulation plans the same clearance as the paper's."""
from __future__ import annotations

import numpy as np

import sfplanner as sf
from benchmarks.formulation import _min_abs_det, scaled_sinusoid
from sfplanner.paper import SINUSOID_QUERY as Q


def test_phi_times_12_with_b_max_1_keeps_the_paper_clearance():
    mech = scaled_sinusoid(12.0)
    res = sf.plan(mech, Q["q_start"], Q["q_goal"], b_max=1.0, r=Q["r"], epsilon=Q["epsilon"], snap_tol=0.12)
    assert res.status == "found"
    assert np.abs(res.b).max() <= 1.0 + 1e-9
    # |det| of the unscaled Phi stays above 1/12 (the paper's b_max = 12) along the resampled path
    assert _min_abs_det(np.asarray(res.path)) >= (1.0 / 12.0) * (1 - 1e-3)
    # and the equations of the unscaled sinusoid hold at every path point
    base = sf.paper.sinusoid()
    assert max(abs(base.phi(q)[0]) for q in res.path) <= 1e-9
