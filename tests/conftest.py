"""Fixtures: the paper's mechanisms written as implicit equations."""
from __future__ import annotations

import pytest

import sfplanner as sf

from tests.implicit_models import Q_G, Q_S, make_sinusoid


@pytest.fixture(scope="session")
def sinusoid():
    return make_sinusoid()


@pytest.fixture(scope="session")
def sinusoid_result(sinusoid):
    """The paper's Sec. IV-A query (Fig. 8 right), planned once per session."""
    return sf.plan(sinusoid, Q_S, Q_G, b_max=12, r=0.25, epsilon=0.25)
