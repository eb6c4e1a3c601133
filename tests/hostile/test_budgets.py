"""Budgets that hold: ``time_limit`` bounds the whole ``plan`` call, ``max_charts`` is exact.

No test asserts on wall-clock time.  The mechanism below stamps every evaluation of its equations
with ``time.perf_counter()``; after ``plan`` returns, the evaluations stamped after the deadline
are the work done past it, and that is bounded by a count that does not depend on the machine:
the projection under way when the deadline passes (at most ``newton_max_iter + 1`` evaluations)
plus one block of a batched check (64 rows).  (Measured wall overrun, for the docs: see
docs/api.md "Limits".)
"""
from __future__ import annotations

import time

import numpy as np
import pytest

import sfplanner as sf
from sfplanner.options import AtlasOptions

from tests.implicit_models import Q_G, Q_S

SIGMA, OMEGA = 0.5, 0.25
#: Evaluations allowed after the deadline: one Newton projection (newton_max_iter + 1, Newton
#: iterations of eq. 9 at most 20 + 1 by default), a batch of the path check (64 rows), and a few
#: single evaluations between them.
AFTER_DEADLINE = (AtlasOptions.newton_max_iter + 1) + 64 + 8


class Stamped:
    """The paper's sinusoid (Sec. IV-A) whose phi stamps each call (and sleeps ``delay`` s)."""

    def __init__(self, delay: float = 0.0) -> None:
        self.delay = delay
        self.stamps: list[float] = []

    def phi(self, q):
        self.stamps.append(time.perf_counter())
        if self.delay:
            time.sleep(self.delay)
        return np.array([q[0] - SIGMA * np.cos(OMEGA * (q[1] * q[1] + q[2] * q[2]))])

    def jacobian(self, q):
        a = OMEGA * (q[1] * q[1] + q[2] * q[2])
        c = 2.0 * SIGMA * OMEGA * np.sin(a)
        return np.array([[1.0, c * q[1], c * q[2]]])

    def hessian(self, q):
        a = OMEGA * (q[1] * q[1] + q[2] * q[2])
        s, c = np.sin(a), np.cos(a)
        k = 2.0 * SIGMA * OMEGA
        h11 = k * (s + 2.0 * OMEGA * q[1] * q[1] * c)
        h12 = k * 2.0 * OMEGA * q[1] * q[2] * c
        h22 = k * (s + 2.0 * OMEGA * q[2] * q[2] * c)
        return np.array([[[0.0, 0.0, 0.0], [0.0, h11, h12], [0.0, h12, h22]]])

    def mechanism(self) -> sf.ImplicitMechanism:
        return sf.ImplicitMechanism(self.phi, ["q1", "q2"], [-1.0, -20.0, -20.0], [1.0, 20.0, 20.0],
                                    jacobian=self.jacobian, hessian=self.hessian, names=["q1", "q2", "q3"])


@pytest.fixture(scope="module", autouse=True)
def compiled():
    """The engine's kernels compiled first (numba: seconds on a first run, which a budget counts)."""
    res = sf.plan(Stamped().mechanism(), Q_S, Q_G, b_max=12, r=0.25, epsilon=0.25)
    assert res.status == "found"


def _after(stamped: Stamped, t_call: float, limit: float) -> int:
    """Evaluations stamped after t_call + limit (plan's own t0 is later: this overcounts, if anything)."""
    return sum(1 for t in stamped.stamps if t > t_call + limit)


def test_time_limit_holds_with_a_slow_mechanism():
    """2 ms per evaluation (the issue's case: 4.9 s for time_limit = 1 through the alpha retries)."""
    st = Stamped(delay=0.002)
    mech = st.mechanism()
    st.stamps.clear()
    t_call = time.perf_counter()
    res = sf.plan(mech, Q_S, Q_G, b_max=12, r=0.1, epsilon=0.25, time_limit=0.5)
    assert res.status == "budget_exhausted" and "time_limit" in res.message
    assert len(st.stamps) > 10, "the budget ran out while working, not before"
    assert _after(st, t_call, 0.5) <= AFTER_DEADLINE


@pytest.mark.parametrize("path_step", [1e-4, 1e-5])
def test_time_limit_holds_during_densification(path_step):
    """A fine path_step: the atlas search ends in about 0.1 s, following the path at that step takes
    minutes (26.6 s for 1e-4 before this bound); the budget stops it."""
    st = Stamped()
    mech = st.mechanism()
    st.stamps.clear()
    t_call = time.perf_counter()
    res = sf.plan(mech, Q_S, Q_G, b_max=12, time_limit=1.0, path_step=path_step)
    assert res.status == "budget_exhausted" and "time_limit" in res.message
    assert _after(st, t_call, 1.0) <= AFTER_DEADLINE


def test_time_limit_holds_in_build_atlas():
    st = Stamped(delay=0.001)
    mech = st.mechanism()
    st.stamps.clear()
    t_call = time.perf_counter()
    atlas = sf.build_atlas(mech, Q_S, b_max=12, r=0.1, time_limit=0.3)
    assert atlas.status == "budget_exhausted" and not atlas.complete
    assert _after(st, t_call, 0.3) <= AFTER_DEADLINE


def test_a_generous_time_limit_changes_nothing(sinusoid_result):
    res = sf.plan(sf.paper.sinusoid(), Q_S, Q_G, b_max=12, r=0.25, epsilon=0.25, time_limit=600)
    assert res.status == "found"
    np.testing.assert_array_equal(res.path, sinusoid_result.path)


@pytest.mark.parametrize("max_charts", [1, 2, 3, 17])
def test_max_charts_is_exact(max_charts):
    mech = sf.paper.sinusoid()
    for planner in ("astar", "anytime"):
        res = sf.plan(mech, Q_S, Q_G, b_max=12, r=0.25, max_charts=max_charts, planner=planner)
        assert res.status == "budget_exhausted"
        assert res.n_charts == len(res.atlas) == max_charts
    atlas = sf.build_atlas(mech, Q_S, b_max=12, r=0.25, max_charts=max_charts)
    assert len(atlas) == max_charts and atlas.status == "budget_exhausted"
