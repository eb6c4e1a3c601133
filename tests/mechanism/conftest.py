"""Fixtures of the mechanism-layer tests: the shipped mechanisms, loaded once per session."""
from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from sfplanner.mechanism import load_mechanism, threerrr

REPO = Path(__file__).resolve().parents[2]
URDF = REPO / "urdf"
SHARED_MODELS = REPO / ".." / "shared" / "models"
ROBOTIQ_XML = SHARED_MODELS / "robotiq_2f85.xml"

#: Every shipped mechanism file.
SHIPPED = ["3rrr", "fivebar", "fourbar", "delta", "robotiq_2f85", "robotiq_2f85_right"]


def load_quiet(path):
    """Load a mechanism, silencing the expected MechanismWarnings (meshes missing, MJCF fix)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_mechanism(path)


@pytest.fixture(scope="session")
def mechanisms():
    return {name: load_quiet(URDF / f"{name}.yaml") for name in SHIPPED}


@pytest.fixture(scope="session")
def rrr(mechanisms):
    return mechanisms["3rrr"]


@pytest.fixture(scope="session")
def paper_rrr():
    return threerrr.paper_mechanism()
