"""The paper's example mechanisms written as implicit equations (shared by the tests)."""
from __future__ import annotations

import numpy as np

import sfplanner as sf
from sfplanner.paper import sinusoid

SIGMA, OMEGA = 0.5, 0.25


def sinusoid_phi(q):
    """Phi of Sec. IV-A, written out again for independent checks."""
    return np.array([q[0] - SIGMA * np.cos(OMEGA * (q[1] ** 2 + q[2] ** 2))])


def make_sinusoid() -> sf.ImplicitMechanism:
    """Sec. IV-A as shipped by the package (exact Jacobian and Hessian)."""
    return sinusoid()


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
