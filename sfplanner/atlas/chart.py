"""Charts of the atlas: center, tangent basis, polytope, and the Newton projection.

A chart C_i maps u in its polytope P_i (R^d) to the manifold through
``x^i = x_i + Psi_i u`` (eq. 8) followed by the orthogonal projection of eq. (9).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import math

import numpy as np
from scipy.linalg import lapack

from ..manifold import Manifold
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
                   max_iter: int, max_dist: float = np.inf) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Project x0 onto M orthogonally to ``basis`` (eq. 9).

    Solves ``F(x) = 0, Psi^T (x - x0) = 0`` by Newton's method from x0.  Returns the
    point and F_x there, or ``(None, None)`` when it does not converge within
    ``max_iter`` iterations or wanders farther than ``max_dist`` from x0 (which eq. 11
    would reject anyway).
    """
    x = np.array(x0, dtype=float)
    d = basis.shape[1]
    nf = manifold.nf
    M = np.empty((nf + d, x.size))
    M[nf:] = basis.T
    # The tangent rows Psi^T (x - x0) = 0 are linear: they hold at x0 and after every
    # Newton step (to rounding), so their right-hand side stays 0.
    rhs = np.zeros(nf + d)
    for _ in range(max_iter + 1):
        F, Fx = manifold.F_and_jacobian(x)
        if float(np.abs(F).max()) <= tol:
            return x, Fx
        rhs[:nf] = F
        M[:nf] = Fx
        _, _, dx, info = _dgesv(M, rhs)
        if info != 0:
            return None, None
        x -= dx
        if not math.isfinite(float(x.sum())):
            return None, None
        step = x - x0
        if float(step @ step) > max_dist * max_dist:
            return None, None
    return None, None
