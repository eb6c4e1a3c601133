"""The paper's example mechanisms written as implicit equations (shared by the tests)."""
from __future__ import annotations

import numpy as np

import sfplanner as sf

SIGMA, OMEGA = 0.5, 0.25


def sinusoid_phi(q):
    return np.array([q[0] - SIGMA * np.cos(OMEGA * (q[1] ** 2 + q[2] ** 2))])


def sinusoid_jac(q):
    a = OMEGA * (q[1] ** 2 + q[2] ** 2)
    c = 2 * SIGMA * OMEGA * np.sin(a)
    return np.array([[1.0, c * q[1], c * q[2]]])


def sinusoid_hess(q):
    a = OMEGA * (q[1] ** 2 + q[2] ** 2)
    H = np.zeros((1, 3, 3))
    for j in (1, 2):
        for k in (1, 2):
            H[0, j, k] = 2 * SIGMA * OMEGA * ((j == k) * np.sin(a) + q[j] * np.cos(a) * 2 * OMEGA * q[k])
    return H


def make_sinusoid(analytic: bool = True) -> sf.ImplicitMechanism:
    """Sec. IV-A: Phi = q1 - sigma cos(omega (q2^2 + q3^2)), v = [q1, q2]."""
    kw = dict(jacobian=sinusoid_jac, hessian=sinusoid_hess) if analytic else {}
    return sf.ImplicitMechanism(sinusoid_phi, [0, 1], [-1, -20, -20], [1, 20, 20], names=["q1", "q2", "q3"], **kw)


#: The paper's query (Sec. IV-A, Fig. 8).
Q_S = np.array([0.0, 4.33, -0.38])
Q_G = np.array([0.0, -4.33, -0.38])


def det_y_sinusoid(q):
    """det(Phi_y) = dPhi/dq3, written out independently of the planner (paper Sec. IV-A)."""
    q = np.atleast_2d(q)
    return 2 * SIGMA * OMEGA * q[:, 2] * np.sin(OMEGA * (q[:, 1] ** 2 + q[:, 2] ** 2))


def torus(R1: float = 0.8, R2: float = 0.5) -> sf.ImplicitMechanism:
    """The ring torus (sqrt(x^2 + y^2) - R1)^2 + z^2 - R2^2 = 0 (Fig. 6, radii swapped to a ring)."""

    def phi(q):
        rho = np.hypot(q[0], q[1])
        return np.array([(rho - R1) ** 2 + q[2] ** 2 - R2 ** 2])

    def jac(q):
        rho = max(np.hypot(q[0], q[1]), 1e-12)
        f = 2 * (rho - R1) / rho
        return np.array([[f * q[0], f * q[1], 2 * q[2]]])

    return sf.ImplicitMechanism(phi, [0, 1], [-2, -2, -2], [2, 2, 2], jacobian=jac, names=["x", "y", "z"])
