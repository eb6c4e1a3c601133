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
#: The shipped YAML files whose model is not in the repository (MuJoCo Menagerie, in ../shared/models).
NEEDS_SHARED = {"robotiq_2f85", "robotiq_2f85_right"}
HAS_SHARED = ROBOTIQ_XML.is_file()
SHARED_REASON = (f"needs {ROBOTIQ_XML.name} (MuJoCo Menagerie, not shipped) in ../shared/models "
                 "beside the clone")
#: Marks a test that reads ../shared/models: it runs where the models are, and is skipped, with the
#: reason in pytest's summary, where they are not.
needs_shared = pytest.mark.skipif(not HAS_SHARED, reason=SHARED_REASON)


def load_quiet(path):
    """Load a mechanism, silencing the expected MechanismWarnings (meshes missing, MJCF fix)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_mechanism(path)


class _Shipped(dict):
    """The shipped mechanisms, each loaded on first use, so that no test depends on another's model;
    one whose model is outside the repository and absent skips the test that asks for it."""

    def __missing__(self, name):
        if name in NEEDS_SHARED and not HAS_SHARED:
            pytest.skip(SHARED_REASON)
        mech = self[name] = load_quiet(URDF / f"{name}.yaml")
        return mech


@pytest.fixture(scope="session")
def mechanisms():
    return _Shipped()


@pytest.fixture(scope="session")
def rrr(mechanisms):
    return mechanisms["3rrr"]


@pytest.fixture(scope="session")
def paper_rrr():
    return threerrr.paper_mechanism()
