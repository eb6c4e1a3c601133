"""Fixtures: the paper's mechanisms written as implicit equations."""
from __future__ import annotations

import os

# The suite runs the kernels compiled (cached on disk), also on a fresh clone: the default
# 'auto' would run a cold cache's first process uncompiled (see sfplanner/_jit.py).
os.environ.setdefault("SFPLANNER_JIT", "compile")

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# Property tests draw the same examples on every run (CI's verdict does not depend on the draw);
# HYPOTHESIS_PROFILE=explore draws fresh ones, to hunt for counterexamples by hand.
settings.register_profile("default", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

import sfplanner as sf  # noqa: E402

from tests.implicit_models import Q_G, Q_S, make_sinusoid  # noqa: E402


@pytest.fixture(scope="session")
def sinusoid():
    return make_sinusoid()


@pytest.fixture(scope="session")
def sinusoid_result(sinusoid):
    """The paper's Sec. IV-A query (Fig. 8 right), planned once per session."""
    return sf.plan(sinusoid, Q_S, Q_G, b_max=12, r=0.25, epsilon=0.25)
