"""Both mechanism kinds satisfy the engine's mechanism contract (sfplanner/contract.py), and the
members it names have the shapes it documents."""
from pathlib import Path

import numpy as np
import pytest

import sfplanner as sf
from sfplanner import paper
from sfplanner.contract import CompilableMechanism, MechanismLike

ROOT = Path(__file__).resolve().parents[1]


def _mechanisms():
    return [("sinusoid", paper.sinusoid()),
            ("finite differences", sf.ImplicitMechanism(lambda q: np.array([q[0] ** 2 + q[1] ** 2 - 1.0]),
                                                        actuated=[0], lower=[-2, -2], upper=[2, 2])),
            ("fivebar (Pinocchio)", sf.load_mechanism(ROOT / "urdf" / "fivebar.yaml")),
            ("3rrr (Pinocchio)", sf.load_mechanism(ROOT / "urdf" / "3rrr.yaml"))]


@pytest.mark.parametrize("name,mech", _mechanisms(), ids=lambda v: v if isinstance(v, str) else "")
def test_mechanisms_satisfy_the_contract(name, mech):
    assert isinstance(mech, MechanismLike), name
    nq, ne = mech.nq, mech.ne
    lo, hi = np.asarray(mech.lower, float), np.asarray(mech.upper, float)
    with np.errstate(invalid="ignore"):
        q = np.where(np.isfinite(lo) & np.isfinite(hi), (lo + hi) / 2, 0.0) + 0.1
    assert len(mech.names) == nq and mech.phi(q).shape == (ne,)
    assert mech.jacobian(q).shape == (ne, nq) and mech.hessian(q).shape == (ne, nq, nq)
    phi, J, H = mech.evaluate(q, 2)
    np.testing.assert_allclose(phi, mech.phi(q), atol=1e-12)
    np.testing.assert_allclose(J, mech.jacobian(q), atol=1e-8)
    assert sorted(list(mech.actuated) + list(mech.unactuated)) == list(range(nq)) and len(mech.unactuated) == ne
    assert np.all(lo < hi)
    assert set(np.asarray(mech.periodic, dtype=int).tolist()) <= set(range(nq))


def test_the_compiled_form_is_recognised():
    assert isinstance(paper.sinusoid(), CompilableMechanism)
    assert not isinstance(sf.load_mechanism(ROOT / "urdf" / "fivebar.yaml"), CompilableMechanism)


def test_an_object_missing_a_member_is_not_a_mechanism():
    class NoHessian:
        nq, ne, names = 2, 1, ("a", "b")
        actuated, unactuated = np.array([0]), np.array([1])
        lower, upper, periodic = np.zeros(2), np.ones(2), np.zeros(0, int)

        def phi(self, q):
            return q[:1]

        def jacobian(self, q):
            return np.eye(1, 2)

        def evaluate(self, q, order=2):
            return self.phi(q), self.jacobian(q), None

    assert not isinstance(NoHessian(), MechanismLike)
