"""The paper's examples, ready to plan on (Bohigas et al. 2013, Sec. IV).

``sinusoid()`` is the three-dimensional example of Sec. IV-A (Figs. 7, 8); its query
is :data:`SINUSOID_QUERY`.  The 3-RRR examples of Sec. IV-B live with the URDF models
(``urdf/3rrr.yaml``) and :mod:`sfplanner.mechanism.threerrr`.
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .mechanism.implicit import ImplicitMechanism

SIGMA = 0.5
OMEGA = 0.25

#: Sec. IV-A query: start, goal, b_max, r, epsilon.
SINUSOID_QUERY = {
    "q_start": [0.0, 4.33, -0.38],
    "q_goal": [0.0, -4.33, -0.38],
    "b_max": 12.0,
    "r": 0.25,
    "epsilon": 0.25,
}


def sinusoid(sigma: float = SIGMA, omega: float = OMEGA) -> ImplicitMechanism:
    """Phi(q) = q1 - sigma cos(omega (q2^2 + q3^2)) on [-1, 1] x [-20, 20]^2, v = [q1, q2].

    det(Phi_y) = dPhi/dq3 = 2 sigma omega q3 sin(omega (q2^2 + q3^2)) (Sec. IV-A).
    Exact Jacobian and Hessian are given, and a compiled ``evaluate_into`` that computes
    the three from one sine and cosine into the engine's arrays (checked against them when
    the mechanism is made).
    """

    def phi(q):
        return np.array([q[0] - sigma * np.cos(omega * (q[1] * q[1] + q[2] * q[2]))])

    def jacobian(q):
        a = omega * (q[1] * q[1] + q[2] * q[2])
        c = 2.0 * sigma * omega * np.sin(a)
        return np.array([[1.0, c * q[1], c * q[2]]])

    def hessian(q):
        a = omega * (q[1] * q[1] + q[2] * q[2])
        s, c = np.sin(a), np.cos(a)
        k = 2.0 * sigma * omega
        h11 = k * (s + 2.0 * omega * q[1] * q[1] * c)
        h12 = k * 2.0 * omega * q[1] * q[2] * c
        h22 = k * (s + 2.0 * omega * q[2] * q[2] * c)
        return np.array([[[0.0, 0.0, 0.0], [0.0, h11, h12], [0.0, h12, h22]]])

    return ImplicitMechanism(phi, ["q1", "q2"], [-1.0, -20.0, -20.0], [1.0, 20.0, 20.0],
                             jacobian=jacobian, hessian=hessian, names=["q1", "q2", "q3"],
                             evaluate_into=_sinusoid_into, evaluate_params=[sigma, omega])


@njit
def _sinusoid_into(q, p, phi, J, H):
    """Phi, Phi_q, Phi_qq of the sinusoid (p = [sigma, omega]) written into phi (1,), J (1, 3), H (1, 3, 3)."""
    sigma, omega = p[0], p[1]
    a = omega * (q[1] * q[1] + q[2] * q[2])
    c = math.cos(a)
    ks = 2.0 * sigma * omega * math.sin(a)
    kc = 4.0 * sigma * omega * omega * c
    phi[0] = q[0] - sigma * c
    J[0, 0] = 1.0
    J[0, 1] = ks * q[1]
    J[0, 2] = ks * q[2]
    for i in range(3):
        H[0, 0, i] = 0.0
        H[0, i, 0] = 0.0
    H[0, 1, 1] = ks + kc * q[1] * q[1]
    H[0, 1, 2] = kc * q[1] * q[2]
    H[0, 2, 1] = H[0, 1, 2]
    H[0, 2, 2] = ks + kc * q[2] * q[2]
