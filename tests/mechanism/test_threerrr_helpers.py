"""The 3-RRR helpers and the cross-check of the Pinocchio layer against the paper's eq. (13)."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

import sfplanner as sf
from sfplanner.mechanism import threerrr

MODES = list(itertools.product((1, -1), repeat=3))
poses = st.tuples(st.floats(-0.5, 2.5), st.floats(-1.0, 2.0), st.floats(-math.pi, math.pi))


def reachable(x, y, th):
    try:
        threerrr.configuration_from_pose(x, y, th, (1, 1, 1))
        return True
    except sf.MechanismError:
        return False


def test_names_follow_the_urdf(rrr):
    assert set(rrr.names) == {"x", "y", "theta", "A1", "A2", "A3", "C1", "C2", "C3"}
    assert [rrr.names[i] for i in rrr.actuated] == ["A1", "A2", "A3"]
    assert sorted(rrr.names[i] for i in rrr.unactuated) == ["C1", "C2", "C3", "theta", "x", "y"]
    assert rrr.unactuated.tolist() == sorted(rrr.unactuated.tolist())
    # angles are periodic coordinates, the platform position is not
    per = {rrr.names[i] for i in rrr.periodic}
    assert per == {"A1", "A2", "A3", "C1", "C2", "C3", "theta"}
    k = rrr.names.index("x")
    assert (rrr.lower[k], rrr.upper[k]) == (-2.5, 4.5)
    assert rrr.lower[rrr.names.index("theta")] == -3.1416


@settings(max_examples=25, deadline=None)
@given(poses, st.sampled_from(MODES))
def test_pose_and_modes_round_trip(rrr, paper_rrr, pose, modes):
    x, y, th = pose
    assume(reachable(x, y, th))
    q = threerrr.configuration_from_pose(x, y, th, modes, rrr)
    qp = threerrr.configuration_from_pose(x, y, th, modes)
    assert np.abs(rrr.phi(q)).max() < 1e-12
    assert np.abs(paper_rrr.phi(qp)).max() < 1e-12
    assert threerrr.working_mode(q, rrr) == modes
    assert threerrr.working_mode(qp) == modes
    for name, v in zip(("x", "y", "theta"), pose):
        assert q[rrr.names.index(name)] == pytest.approx(v)
    np.testing.assert_allclose(np.angle(np.exp(1j * (threerrr.to_paper(q, rrr) - qp))), 0.0, atol=1e-12)
    # the working mode is the orientation of triangle A_i C_i B_i, read from frame positions
    pos = rrr.frame_positions(q)
    for i in range(3):
        a = threerrr.A_POINTS[i]
        c = pos[f"leg{i + 1}_link2"][:2]  # the elbow joint C_i
        b = pos[f"platform_B{i + 1}"][:2]
        cross = (c - a)[0] * (b - a)[1] - (c - a)[1] * (b - a)[0]
        assert np.sign(cross) == modes[i]


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_phi_equals_the_papers_everywhere(rrr, paper_rrr, seed):
    """At any q (closed or not) the Pinocchio Phi is eq. (13) row for row; Phi_q maps by the chain rule."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-3, 3, rrr.nq)
    qp = threerrr.to_paper(q, rrr)
    np.testing.assert_allclose(rrr.phi(q), paper_rrr.phi(qp), atol=1e-12)
    J, Jp = rrr.jacobian(q), paper_rrr.jacobian(qp)
    for i in (1, 2, 3):
        a, c = rrr.names.index(f"A{i}"), rrr.names.index(f"C{i}")
        np.testing.assert_allclose(J[:, c], Jp[:, 5 + i], atol=1e-12)            # d/dC_i = d/dphi_i2
        np.testing.assert_allclose(J[:, a], Jp[:, 2 + i] + Jp[:, 5 + i], atol=1e-12)
    for n, k in (("x", 0), ("y", 1), ("theta", 2)):
        np.testing.assert_allclose(J[:, rrr.names.index(n)], Jp[:, k], atol=1e-12)


@pytest.mark.parametrize("modes", MODES)
def test_det_phi_y_equals_the_papers_up_to_sign(rrr, paper_rrr, modes):
    """|det(Phi_y)| of the URDF model equals the paper's (Sec. IV-B), with one fixed sign."""
    signs = set()
    for pose in [(0.4, -0.6, 0.0), (1.4, 1.5, 0.0), (-0.3, -0.9, 0.0), (0.5, 1.9, -math.pi / 2), (1.0, 0.3, 0.4)]:
        if not reachable(*pose):
            continue
        q = threerrr.configuration_from_pose(*pose, modes, rrr)
        qp = threerrr.configuration_from_pose(*pose, modes)
        d = rrr.det_phi_y(q)
        dp = np.linalg.det(paper_rrr.jacobian(qp)[:, paper_rrr.unactuated])
        assert abs(d) == pytest.approx(abs(dp), rel=1e-10)
        signs.add(np.sign(d) * np.sign(dp))
    assert len(signs) == 1  # the sign is set by the column order only


def test_paper_mechanism_derivatives(paper_rrr):
    rng = np.random.default_rng(5)
    h = 1e-6
    for _ in range(5):
        q = rng.uniform(-3, 3, 9)
        E = np.eye(9) * h
        Jfd = np.stack([(paper_rrr.phi(q + e) - paper_rrr.phi(q - e)) / (2 * h) for e in E], axis=-1)
        Hfd = np.stack([(paper_rrr.jacobian(q + e) - paper_rrr.jacobian(q - e)) / (2 * h) for e in E], axis=-1)
        np.testing.assert_allclose(paper_rrr.jacobian(q), Jfd, atol=1e-8)
        np.testing.assert_allclose(paper_rrr.hessian(q), Hfd, atol=1e-8)
        phi, J, H = paper_rrr.evaluate(q, 2)
        np.testing.assert_array_equal(J, paper_rrr.jacobian(q))


def test_paper_query_endpoints_have_the_papers_clearance(rrr):
    """The Fig. 11 endpoints lie in M with b_max = 3.333 (|b| about 2.48)."""
    for pose in [(0.4, -0.6, 0.0), (1.4, 1.5, 0.0)]:
        q = threerrr.configuration_from_pose(*pose, "+++", rrr)
        assert 2.0 < abs(1 / rrr.det_phi_y(q)) < 3.333


def test_helper_errors():
    with pytest.raises(sf.MechanismError, match="leg 1 cannot reach"):
        threerrr.configuration_from_pose(-3.0, -3.0, 0.0, "+++")
    with pytest.raises(sf.MechanismError, match="three signs"):
        threerrr.configuration_from_pose(0.4, -0.6, 0.0, "++")
    with pytest.raises(sf.MechanismError, match="three signs"):
        threerrr.configuration_from_pose(0.4, -0.6, 0.0, (1, 0, 1))
    assert threerrr.configuration_from_pose(0.4, -0.6, 0.0, "(+,-,+)").shape == (9,)
    fivebar_like = type("M", (), {"names": ("a", "b")})()
    with pytest.raises(sf.MechanismError, match="no joint"):
        threerrr.to_paper(np.zeros(2), fivebar_like)
