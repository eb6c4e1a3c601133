"""Charts of the atlas: center, tangent basis, polytope, and the Newton projection.

A chart C_i maps u in its polytope P_i (R^d) to the manifold through
``x^i = x_i + Psi_i u`` (eq. 8) followed by the orthogonal projection of eq. (9).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import math

import numpy as np
from scipy.linalg import lapack

from ..manifold import CONVERGED, FAILED, OK, SINGULAR_DET, Manifold, _newton_step
from .polytope import Polytope

_dgesv = lapack.dgesv


@dataclass
class Chart:
    """One chart: ``center`` (nx,), ``basis`` Psi (nx, d), ``polytope`` P in R^d."""

    center: np.ndarray
    basis: np.ndarray
    polytope: Polytope
    in_domain: bool
    parent: int = -1
    neighbors: list[int] = field(default_factory=list)
    failed: bool = False  # an expansion from this chart was given up (see AtlasOptions.min_alpha)

    def coords(self, manifold: Manifold, x: np.ndarray) -> np.ndarray:
        """Tangent coordinates u = Psi^T (x - center) (periodic difference)."""
        return self.basis.T @ manifold.diff(x, self.center)

    def is_open(self) -> bool:
        return self.in_domain and not self.failed and self.polytope.is_open()


def newton_project(manifold: Manifold, x0: np.ndarray, basis: np.ndarray, *, tol: float,
                   max_iter: int, max_dist: float = np.inf,
                   origin: np.ndarray | None = None) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Project a point onto M orthogonally to ``basis`` (eq. 9).

    Solves ``F(x) = 0, Psi^T (x - origin) = 0`` by Newton's method started at x0, one
    compiled kernel call per iteration (:func:`sfplanner.manifold._newton_step`); a mechanism
    with ``evaluate_into`` is evaluated into arrays the manifold keeps (no allocation, no
    conversion), others through their ``evaluate``.
    ``origin`` defaults to x0; a caller with a better first guess passes it as x0 and the
    point to project as ``origin`` (same result, fewer iterations); ``x0 - origin`` must be
    orthogonal to ``basis``, as the tangent rows are not re-imposed.  Returns the point and
    F_x there, or ``(None, None)`` when it does not converge within ``max_iter``
    iterations or wanders farther than ``max_dist`` from ``origin`` (which eq. 11 would
    reject anyway).
    """
    m = manifold
    x = np.array(x0, dtype=float)
    x0 = x.copy() if origin is None else np.array(origin, dtype=float)
    F = np.empty(m.nf)
    Fx = np.empty((m.nf, m.nx))
    max_dist2 = max_dist * max_dist
    nq, order, y, fidx, fval, avoid, bs = m.nq, m._order, m.y, m.fixed_idx, m.fixed_val, m.avoid, m.b_scale
    into = m._into
    if into is not None:
        params = m._into_params
        phi, J, H = m._into_out
        q = x[:nq]  # a view: follows the in-place updates of x
    for _ in range(max_iter + 1):
        if into is not None:
            into(q, params, phi, J, H)
        else:
            phi, J, H = m._arrays(m._mech_eval(x[:nq], order), x)
        st = _newton_step(phi, J, H, x, x0, basis, y, fidx, fval, avoid, bs, tol, max_dist2, F, Fx)
        if st == OK:
            continue
        if st == CONVERGED:
            return x, Fx
        if st == SINGULAR_DET:  # |det(Phi_y)| ~ 0 (outside D): the slow, exact step
            F, Fx = m.F_and_jacobian(x)
            if float(np.abs(F).max()) <= tol:
                return x, Fx
            _, _, dx, info = _dgesv(np.vstack([Fx, basis.T]), np.concatenate([F, np.zeros(basis.shape[1])]))
            if info != 0:
                return None, None
            x -= dx
            step = x - x0
            if not math.isfinite(float(step @ step)) or float(step @ step) > max_dist2:
                return None, None
            continue
        if st == FAILED:
            return None, None
        raise m._eval_error(st, x)
    return None, None
