"""A 6-6 Gough-Stewart platform in equation form, and its planning queries (issue 15).

Coordinates ``q = [x, y, z, roll, pitch, yaw, l1, ..., l6]``: the platform pose (position of its
center in the base frame and ZYX Euler angles, ``R = Rz(yaw) Ry(pitch) Rx(roll)``) and the six
leg lengths, which are the actuators.  The loop equations, one per leg (base anchor ``b_i``,
platform anchor ``a_i`` in the platform frame)::

    Phi_i(q) = |p + R a_i - b_i|^2 - l_i^2 = 0,        i = 1..6

so y = the pose and v = the legs: ``Phi_y`` is the 6x6 Jacobian of the legs' squared lengths with
respect to the pose, and a forward singularity is where it drops rank (the platform gains a
freedom with the legs locked).  Jacobian and Hessian are exact (derived below, in
:func:`_stewart_into`), evaluated by one compiled kernel.

The orientation parametrisation is singular only at ``pitch = +-pi/2``; the bounds keep
``|roll|, |pitch| <= 1.2`` rad, and ``yaw`` is periodic, so it is singularity-free around every
query.  Geometry (:data:`BASE_RADIUS`, ...): a symmetric hexapod with anchor pairs 2 x 10 degrees
apart, base radius 1, platform radius 0.6, home height 1 (lengths in metres, say).

**b_max from the leg forces** (the paper's Sec. V: the clearance "determined by the range of
forces supported by the actuators").  At equilibrium under a wrench ``tau`` on the pose
coordinates, ``Phi_y^T lam = tau`` and the leg forces are ``f_i = 2 l_i lam_i``, so
``lam = b adj(Phi_y)^T tau``: the forces grow with ``|b| = 1/|det(Phi_y)|``.  :func:`b_max` is
``FORCE_MARGIN`` times ``|b|`` at the home pose: paths keep ``|det(Phi_y)|`` above a third of its
home value; :func:`leg_forces` gives the forces, and the benchmarks report the largest leg force
along the paths found relative to the home pose's (under the platform's weight).
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .mechanism.implicit import ImplicitMechanism

BASE_RADIUS = 1.0
PLATFORM_RADIUS = 0.6
#: Half the angle between the two anchors of a pair, base and platform (radians).
HALF_PAIR = math.radians(10.0)
HOME_HEIGHT = 1.0
NAMES = ("x", "y", "z", "roll", "pitch", "yaw", "l1", "l2", "l3", "l4", "l5", "l6")
POSE = ("x", "y", "z", "roll", "pitch", "yaw")
LEGS = ("l1", "l2", "l3", "l4", "l5", "l6")
#: Bounds of q: position (m), roll and pitch (rad; the Euler parametrisation is singular at
#: pitch = +-pi/2), yaw (periodic, a full turn), leg strokes (m).
LOWER = (-0.8, -0.8, 0.4, -1.2, -1.2, -math.pi, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5)
UPPER = (0.8, 0.8, 1.8, 1.2, 1.2, math.pi, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2)
#: The home pose: centered, level, at HOME_HEIGHT (all legs 1.2 long).
HOME = (0.0, 0.0, HOME_HEIGHT, 0.0, 0.0, 0.0)
#: b_max = FORCE_MARGIN * |b(home)|: |det(Phi_y)| kept above 1/FORCE_MARGIN of its home value.
FORCE_MARGIN = 3.0


def anchors(rb: float = BASE_RADIUS, rp: float = PLATFORM_RADIUS, half: float = HALF_PAIR) -> tuple[np.ndarray, np.ndarray]:
    """(base anchors b (6, 3), platform anchors a (6, 3) in the platform frame).

    Base pairs at 0, 120, 240 degrees +- ``half``; platform pairs at 60, 180, 300 degrees +- ``half``;
    leg i joins base anchor i to the nearer anchor of the neighbouring platform pair (the usual
    zig-zag)."""
    tb = [0.0 - half, 0.0 + half, 2 * math.pi / 3 - half, 2 * math.pi / 3 + half, 4 * math.pi / 3 - half,
          4 * math.pi / 3 + half]
    tp = [-math.pi / 3 + half, math.pi / 3 - half, math.pi / 3 + half, math.pi - half, math.pi + half,
          5 * math.pi / 3 - half]
    b = np.array([[rb * math.cos(t), rb * math.sin(t), 0.0] for t in tb])
    a = np.array([[rp * math.cos(t), rp * math.sin(t), 0.0] for t in tp])
    return b, a


def _factors(c, s, axis):
    """R, dR, d2R of an elementary rotation (axis 0 = x, 1 = y, 2 = z) with cos c, sin s."""
    R = np.zeros((3, 3, 3))  # [order, row, col]
    i, j = (1, 2) if axis == 0 else ((2, 0) if axis == 1 else (0, 1))
    R[0, axis, axis] = 1.0
    R[0, i, i] = c
    R[0, j, j] = c
    R[0, i, j] = -s
    R[0, j, i] = s
    R[1, i, i] = -s
    R[1, j, j] = -s
    R[1, i, j] = -c
    R[1, j, i] = c
    R[2, i, i] = -c
    R[2, j, j] = -c
    R[2, i, j] = s
    R[2, j, i] = -s
    return R


_factors_jit = njit(_factors)


@njit
def _mat3(A, B):
    C = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += A[i, k] * B[k, j]
            C[i, j] = acc
    return C


@njit
def _rotations(roll, pitch, yaw):
    """R (3, 3), dR (3, 3, 3) [k = roll, pitch, yaw] and d2R (3, 3, 3, 3) [j, k] of
    R = Rz(yaw) Ry(pitch) Rx(roll)."""
    F = np.empty((3, 3, 3, 3))  # [factor (z, y, x), order, row, col]
    F[0] = _factors_jit(math.cos(yaw), math.sin(yaw), 2)
    F[1] = _factors_jit(math.cos(pitch), math.sin(pitch), 1)
    F[2] = _factors_jit(math.cos(roll), math.sin(roll), 0)
    fac = (2, 1, 0)  # the factor of roll, pitch, yaw
    R = _mat3(_mat3(F[0, 0], F[1, 0]), F[2, 0])
    dR = np.empty((3, 3, 3))
    d2R = np.empty((3, 3, 3, 3))
    for k in range(3):
        o = np.zeros(3, dtype=np.int64)
        o[fac[k]] = 1
        dR[k] = _mat3(_mat3(F[0, o[0]], F[1, o[1]]), F[2, o[2]])
        for j in range(3):
            o2 = np.zeros(3, dtype=np.int64)
            o2[fac[k]] += 1
            o2[fac[j]] += 1
            d2R[j, k] = _mat3(_mat3(F[0, o2[0]], F[1, o2[1]]), F[2, o2[2]])
    return R, dR, d2R


@njit
def _stewart_into(q, p, phi, J, H):
    """Phi (6,), Phi_q (6, 12), Phi_qq (6, 12, 12) of the platform; p = [b (18), a (18)] anchors.

    With e_i = p + R a_i - b_i, s_k = dR/dtheta_k a_i, s_jk = d2R/dtheta_j dtheta_k a_i:
    dPhi_i/dp = 2 e_i, dPhi_i/dtheta_k = 2 e_i . s_k, dPhi_i/dl_i = -2 l_i; the second
    derivatives 2 I (p, p), 2 s_k (p, theta_k), 2 (s_j . s_k + e_i . s_jk) (theta_j, theta_k), -2 (l_i, l_i).
    """
    R, dR, d2R = _rotations(q[3], q[4], q[5])
    for i in range(6):
        for c in range(12):
            J[i, c] = 0.0
            for c2 in range(12):
                H[i, c, c2] = 0.0
    e = np.empty(3)
    s = np.empty((3, 3))
    for i in range(6):
        a0, a1, a2 = p[18 + 3 * i], p[19 + 3 * i], p[20 + 3 * i]
        for r in range(3):
            e[r] = q[r] + R[r, 0] * a0 + R[r, 1] * a1 + R[r, 2] * a2 - p[3 * i + r]
            for k in range(3):
                s[k, r] = dR[k, r, 0] * a0 + dR[k, r, 1] * a1 + dR[k, r, 2] * a2
        li = q[6 + i]
        phi[i] = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] - li * li
        for r in range(3):
            J[i, r] = 2.0 * e[r]
            H[i, r, r] = 2.0
        for k in range(3):
            J[i, 3 + k] = 2.0 * (e[0] * s[k, 0] + e[1] * s[k, 1] + e[2] * s[k, 2])
            for r in range(3):
                H[i, r, 3 + k] = 2.0 * s[k, r]
                H[i, 3 + k, r] = 2.0 * s[k, r]
            for j in range(3):
                acc = s[j, 0] * s[k, 0] + s[j, 1] * s[k, 1] + s[j, 2] * s[k, 2]
                for r in range(3):
                    acc += e[r] * (d2R[j, k, r, 0] * a0 + d2R[j, k, r, 1] * a1 + d2R[j, k, r, 2] * a2)
                H[i, 3 + j, 3 + k] = 2.0 * acc
        J[i, 6 + i] = -2.0 * li
        H[i, 6 + i, 6 + i] = -2.0


def gough_stewart(rb: float = BASE_RADIUS, rp: float = PLATFORM_RADIUS, half: float = HALF_PAIR) -> ImplicitMechanism:
    """The platform as an :class:`ImplicitMechanism` (legs actuated, yaw periodic; see the module docstring)."""
    b, a = anchors(rb, rp, half)
    params = np.concatenate([b.reshape(-1), a.reshape(-1)])

    def _all(q):
        q = np.asarray(q, dtype=float)
        phi, J, H = np.empty(6), np.empty((6, 12)), np.empty((6, 12, 12))
        _stewart_into(q, params, phi, J, H)
        return phi, J, H

    def phi(q):
        q = np.asarray(q, dtype=float)
        R = rotation(q[3], q[4], q[5])
        e = q[:3] + a @ R.T - b
        return np.einsum("ij,ij->i", e, e) - q[6:] ** 2

    return ImplicitMechanism(phi, list(LEGS), list(LOWER), list(UPPER), jacobian=lambda q: _all(q)[1],
                             hessian=lambda q: _all(q)[2], names=list(NAMES), periodic=["yaw"],
                             evaluate_into=_stewart_into, evaluate_params=params)


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), (3, 3)."""
    return _rotations(float(roll), float(pitch), float(yaw))[0]


def configuration(pose, rb: float = BASE_RADIUS, rp: float = PLATFORM_RADIUS, half: float = HALF_PAIR) -> np.ndarray:
    """q for a platform pose ``[x, y, z, roll, pitch, yaw]``: the leg lengths by inverse kinematics."""
    pose = np.asarray(pose, dtype=float).reshape(6)
    b, a = anchors(rb, rp, half)
    e = pose[:3] + a @ rotation(*pose[3:]).T - b
    return np.concatenate([pose, np.linalg.norm(e, axis=1)])


def det_y(mech: ImplicitMechanism, q) -> float:
    """det(Phi_y): Phi's 6x6 Jacobian with respect to the pose."""
    return float(np.linalg.det(np.asarray(mech.jacobian(np.asarray(q, dtype=float)))[:, :6]))


def leg_forces(mech: ImplicitMechanism, q, wrench) -> np.ndarray:
    """Leg forces (6,) (N, positive = pushing) balancing a generalized force ``wrench`` (6,) on the
    pose coordinates (force on x, y, z; torques on the Euler angles): ``Phi_y^T lam = -wrench``,
    ``f_i = 2 l_i lam_i``."""
    q = np.asarray(q, dtype=float)
    J = np.asarray(mech.jacobian(q))
    lam = np.linalg.solve(J[:, :6].T, -np.asarray(wrench, dtype=float))
    return 2.0 * q[6:] * lam



def home_b(mech: ImplicitMechanism | None = None) -> float:
    """|b| = 1/|det(Phi_y)| at the home pose (about 0.00504 for the default geometry)."""
    mech = mech if mech is not None else gough_stewart()
    return 1.0 / abs(det_y(mech, configuration(HOME)))


def b_max(mech: ImplicitMechanism | None = None, margin: float = FORCE_MARGIN) -> float:
    """The clearance bound ``margin * |b(home)|`` (see the module docstring): |det(Phi_y)| is kept
    above ``1/margin`` of its home value, so the leg forces under a given wrench grow at most about
    ``margin`` times (times the change of adj(Phi_y), measured along the paths by the benchmarks)."""
    return float(margin) * home_b(mech)


#: The query set: platform poses [x, y, z, roll, pitch, yaw] (legs by inverse kinematics), the
#: coordinates held (``fixed``), the chart radius, and what is expected.  |b| <= b_max() at every end.
QUERIES: dict[str, dict] = {
    # 6 DoF, a 2.6 rad (149 degree) turn about the vertical, up high where |det(Phi_y)| allows it
    "stewart_rotate": {"start": (0.1, -0.1, 1.35, 0.1, -0.1, -1.3), "goal": (-0.1, 0.1, 1.45, -0.1, 0.1, 1.3),
                       "fixed": None, "r": 0.3, "expect": "found"},
    # 6 DoF, translation and tilt across the workspace
    "stewart_move": {"start": (0.4, 0.3, 0.8, 0.2, 0.0, 0.3), "goal": (-0.4, -0.3, 1.3, -0.2, 0.2, -0.3),
                     "fixed": None, "r": 0.3, "expect": "found"},
    # 5 DoF: the height held at 1 (z fixed), a 1.8 rad turn with a translation
    "stewart_5dof": {"start": (0.3, 0.0, 1.0, 0.1, 0.0, -0.9), "goal": (-0.3, 0.2, 1.0, -0.1, 0.1, 0.9),
                     "fixed": {"z": 1.0}, "r": 0.3, "expect": "found"},
    # 4 DoF: roll and pitch held at 0 (x, y, z, yaw free: Schoenflies motions)
    "stewart_4dof": {"start": (0.3, 0.0, 0.9, 0.0, 0.0, -0.9), "goal": (-0.3, 0.2, 1.2, 0.0, 0.0, 0.9),
                     "fixed": {"roll": 0.0, "pitch": 0.0}, "r": 0.3, "expect": "found"},
    # impossible within b_max (within any): the goal is turned 2.3 rad, past the twist singularity at
    # about 90 degrees, so det(Phi_y) has the other sign there (|b| = 0.0044 <= b_max at both ends)
    "stewart_twist_nopath": {"start": HOME, "goal": (0.0, 0.0, 1.2, 0.0, 0.0, 2.3), "fixed": None, "r": 0.3,
                             "expect": "no_path"},
}


def query(name: str, mech: ImplicitMechanism | None = None) -> dict:
    """``sf.plan`` arguments of a query of :data:`QUERIES`: ``q_start``, ``q_goal`` (configurations),
    ``b_max``, ``r``, ``epsilon``, ``fixed``; plus ``expect``."""
    if name not in QUERIES:
        raise KeyError(f"unknown Stewart query {name!r}; known: {sorted(QUERIES)}")
    spec = QUERIES[name]
    return {"q_start": configuration(spec["start"]), "q_goal": configuration(spec["goal"]),
            "b_max": b_max(mech), "r": spec["r"], "epsilon": 0.25, "fixed": spec["fixed"],
            "expect": spec["expect"]}
