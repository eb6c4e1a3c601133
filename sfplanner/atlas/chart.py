"""Charts of the atlas: center, tangent basis, polytope (the projection is Manifold.project).

A chart C_i maps u in its polytope P_i (R^d) to the manifold through
``x^i = x_i + Psi_i u`` (eq. 8) followed by the orthogonal projection of eq. (9).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..manifold import Manifold
from .polytope import Polytope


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
    """Project a point onto M orthogonally to ``basis`` (eq. 9): :meth:`Manifold.project`."""
    return manifold.project(x0, basis, tol=tol, max_iter=max_iter, max_dist=max_dist, origin=origin)
