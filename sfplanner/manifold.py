"""The manifold the planner explores, and its domain D (paper Sec. III-A).

With singularity avoidance, ``x = [q, b]`` and (eqs. 5, 6)::

    F(x) = [ Phi(q) ; q_f - value_f (fixed coordinates) ; det(Phi_y(q)) * b - 1 ]

whose Jacobian is exact: the last row is ``[b * d det/dq, det]`` with
``d det(A)/dq_k = det(A) tr(A^-1 dA/dq_k)`` and ``dA/dq_k = H[:, y, k]``.  Without
avoidance, ``x = q`` and ``F = [Phi ; fixed]``.  The domain D is the box of the
coordinate bounds times ``|b| <= b_max``; periodic coordinates are checked modulo 2 pi.

This module only sees the mechanism's equations (phi, jacobian, hessian); it knows
nothing of URDF.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from scipy.linalg import lapack

from ._jit import njit
from .errors import NumericalError, QueryError

_dgeqrf = lapack.dgeqrf
_dorgqr = lapack.dorgqr

TWO_PI = 2.0 * np.pi


def adjugate(A: np.ndarray, det: float | None = None) -> np.ndarray:
    """adj(A) = det(A) A^-1, also where A is singular (via the SVD)."""
    n = A.shape[0]
    if n == 1:
        return np.ones((1, 1))
    det = np.linalg.det(A) if det is None else det
    if abs(det) > 1e-10:  # inside D, |det| >= 1 / b_max: the plain formula is accurate
        return det * np.linalg.inv(A)
    U, S, Vt = np.linalg.svd(A)
    others = np.array([np.prod(np.delete(S, i)) for i in range(n)])
    return np.linalg.det(U) * np.linalg.det(Vt) * (Vt.T * others) @ U.T


class Manifold:
    """F(x) = 0 for a mechanism, with fixed coordinates and optional b (eq. 6).

    Attributes: ``nx`` ambient dimension, ``nf`` number of equations, ``d`` manifold
    dimension, ``period`` (nx,) periods (2 pi on periodic coordinates, else 0),
    ``lower``/``upper`` (nx,) bounds of D.
    """

    def __init__(self, mech, *, b_max: float | None, avoid_singularities: bool = True,
                 fixed: Mapping[int | str, float] | None = None) -> None:
        self.mech = mech
        self.nq = int(mech.nq)
        self.ne = int(mech.ne)
        self.avoid = bool(avoid_singularities)
        self.b_max = None if b_max is None else float(b_max)
        self.y = np.asarray(mech.unactuated, dtype=int)
        fixed = dict(fixed or {})
        idx, val = [], []
        for key, value in fixed.items():
            if isinstance(key, str):
                if key not in mech.names:
                    raise QueryError(f"fixed: unknown coordinate {key!r}; known: {list(mech.names)}")
                k = list(mech.names).index(key)
            else:
                try:
                    k = int(key)
                except (TypeError, ValueError):
                    raise QueryError(f"fixed: expected a coordinate index or name, got {key!r}") from None
                if not 0 <= k < self.nq:
                    raise QueryError(f"fixed: coordinate index {key!r} out of range 0..{self.nq - 1}")
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise QueryError(f"fixed: value of {key!r} must be a number, got {value!r}") from None
            if not np.isfinite(v):
                raise QueryError(f"fixed: value of {key!r} must be finite, got {value!r}")
            if k in idx:
                raise QueryError(f"fixed: coordinate {mech.names[k]!r} given twice")
            idx.append(k)
            val.append(v)
        self.fixed_idx = np.asarray(idx, dtype=int)
        self.fixed_val = np.asarray(val, dtype=float)
        self.nfix = len(idx)
        self.d = self.nq - self.ne - self.nfix
        if self.d < 1:
            raise QueryError(
                f"fixed: {self.nfix} fixed coordinates leave no freedom (mobility {self.nq - self.ne})"
            )
        self.nx = self.nq + (1 if self.avoid else 0)
        self.nf = self.nx - self.d
        self.period = np.zeros(self.nx)
        periodic = np.asarray(getattr(mech, "periodic", []), dtype=int)
        self.period[periodic] = TWO_PI
        self.is_periodic = self.period > 0
        lo = np.asarray(mech.lower, dtype=float)
        hi = np.asarray(mech.upper, dtype=float)
        if self.avoid:
            lo = np.append(lo, -self.b_max)
            hi = np.append(hi, self.b_max)
        # periodic coordinates whose bounds span a full turn are unbounded
        span_all = self.is_periodic & ((hi - lo) >= TWO_PI - 1e-9)
        self.lower = np.where(span_all, -np.inf, lo)
        self.upper = np.where(span_all, np.inf, hi)
        self._check_periodic_bound = self.is_periodic & np.isfinite(self.lower)
        self._any_periodic_bound = bool(self._check_periodic_bound.any())
        self._lo_plain = np.where(self.is_periodic, -np.inf, self.lower)
        self._hi_plain = np.where(self.is_periodic, np.inf, self.upper)
        self._plain_bound = ~self.is_periodic
        self._eval = getattr(mech, "evaluate", None)
        self._fixed_rows = self.ne + np.arange(self.nfix)
        self._any_periodic = bool(self.is_periodic.any())
        self._periodic_idx = np.nonzero(self.is_periodic)[0]
        names = list(mech.names)
        self.coordinate_names: tuple[str, ...] = tuple(names + (["b"] if self.avoid else []))

    # -- geometry ------------------------------------------------------------------
    def diff(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a - b with periodic coordinates wrapped into [-pi, pi)."""
        d = np.subtract(a, b, dtype=float)
        if self._any_periodic:
            idx = self._periodic_idx
            p = d[..., idx]
            d[..., idx] = p - TWO_PI * np.round(p / TWO_PI)
        return d

    def distance(self, a: np.ndarray, b: np.ndarray) -> float:
        d = self.diff(a, b)
        return math.sqrt(float(d @ d))

    def in_domain(self, x: np.ndarray) -> bool:
        """Whether x lies in D (bounds, |b| <= b_max), periodic bounds modulo 2 pi."""
        if (x < self._lo_plain).any() or (x > self._hi_plain).any():
            return False
        cp = self._check_periodic_bound
        if self._any_periodic_bound:
            rel = np.mod(x[cp] - self.lower[cp], TWO_PI)
            if np.any(rel > self.upper[cp] - self.lower[cp]):
                return False
        return True

    def domain_violation(self, x: np.ndarray) -> str | None:
        """A sentence naming the first bound x violates, or None."""
        if self.in_domain(x):
            return None
        names = self.coordinate_names
        for k in range(self.nx):
            if self.is_periodic[k] and np.isfinite(self.lower[k]):
                rel = np.mod(x[k] - self.lower[k], TWO_PI)
                if rel > self.upper[k] - self.lower[k]:
                    return f"{names[k]} = {x[k]:.6g} is outside [{self.lower[k]:.6g}, {self.upper[k]:.6g}] (mod 2 pi)"
            elif not self.is_periodic[k] and not (self.lower[k] <= x[k] <= self.upper[k]):
                if names[k] == "b":
                    return f"|b| = |1/det(Phi_y)| = {abs(x[k]):.6g} exceeds b_max = {self.b_max:.6g}"
                return f"{names[k]} = {x[k]:.6g} is outside [{self.lower[k]:.6g}, {self.upper[k]:.6g}]"
        return "outside the domain"

    # -- equations -----------------------------------------------------------------
    def _mech_eval(self, q: np.ndarray, order: int):
        if self._eval is not None:
            return self._eval(q, order)
        m = self.mech
        if order == 0:
            return (m.phi(q),)
        if order == 1:
            return m.phi(q), m.jacobian(q)
        return m.phi(q), m.jacobian(q), m.hessian(q)

    def det_y(self, q: np.ndarray) -> float:
        """det(Phi_y(q))."""
        _, J = self._mech_eval(q, 1)
        return float(np.linalg.det(J[:, self.y]))

    def F(self, x: np.ndarray) -> np.ndarray:
        """F(x), shape (nf,)."""
        q = x[: self.nq]
        ne = self.ne
        out = np.empty(self.nf)
        if self.avoid:
            phi, J = self._mech_eval(q, 1)
            out[:ne] = phi
            out[-1] = np.linalg.det(J[:, self.y]) * x[-1] - 1.0
        else:
            out[:ne] = self._mech_eval(q, 0)[0]
        if self.nfix:
            out[ne:ne + self.nfix] = q[self.fixed_idx] - self.fixed_val
        return out

    def F_and_jacobian(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F(x) (nf,) and its exact Jacobian F_x (nf, nx)."""
        q = x[: self.nq]
        if self.avoid:
            phi, J, H = self._mech_eval(q, 2)
            F, Fx, ok = _assemble_avoid(np.asarray(phi, dtype=float), np.asarray(J, dtype=float),
                                        np.asarray(H, dtype=float), x, self.y, self.fixed_idx, self.fixed_val)
            if not ok:  # det(Phi_y) ~ 0: the adjugate by the SVD
                A = J[:, self.y]
                Fx[-1, : self.nq] = x[-1] * (adjugate(A).T.reshape(-1) @ H[:, self.y, :].reshape(-1, self.nq))
        else:
            phi, J = self._mech_eval(q, 1)
            F, Fx = _assemble_plain(np.asarray(phi, dtype=float), np.asarray(J, dtype=float), x,
                                    self.fixed_idx, self.fixed_val)
        # one reduction: NaN/inf anywhere makes the sum non-finite
        if not math.isfinite(float(F.sum()) + float(Fx.sum())):
            if not (np.isfinite(F).all() and np.isfinite(Fx).all()):
                raise NumericalError(f"F or its Jacobian is not finite at x = {np.array2string(x, precision=6)}")
        return F, Fx

    def tangent_basis(self, Fx: np.ndarray) -> np.ndarray | None:
        """Orthonormal basis (nx, d) of ker(F_x), or None when F_x is rank deficient.

        The last d columns of the complete Q of ``F_x^T = Q R`` (Householder QR).
        """
        nx, nf = self.nx, self.nf
        qr, tau, _, info = _dgeqrf(Fx.T)
        diag = np.abs(np.diagonal(qr)[:nf])
        scale = max(1.0, float(np.abs(Fx).max()))
        if info != 0 or diag.min() <= 1e-10 * scale:
            return None
        full = np.zeros((nx, nx), order="F")
        full[:, :nf] = qr
        taus = np.zeros(nx)
        taus[:nf] = tau
        Q, _, info = _dorgqr(full, taus)
        if info != 0:
            return None
        return np.ascontiguousarray(Q[:, nf:])

    def lift(self, q: np.ndarray) -> np.ndarray:
        """x = [q, b(q)] (eq. 7), or q when not avoiding singularities."""
        q = np.asarray(q, dtype=float)
        if not self.avoid:
            return q.copy()
        det = self.det_y(q)
        b = np.inf if det == 0 else 1.0 / det
        return np.append(q, b)


@njit
def _fill_common(F, Fx, phi, J, x, fixed_idx, fixed_val):
    """Rows of Phi and of the fixed coordinates: F[:ne + nfix] and their Jacobian."""
    ne, nq = J.shape
    for i in range(ne):
        F[i] = phi[i]
        for k in range(nq):
            Fx[i, k] = J[i, k]
    for t in range(fixed_idx.shape[0]):
        k = fixed_idx[t]
        F[ne + t] = x[k] - fixed_val[t]
        Fx[ne + t, k] = 1.0


@njit
def _assemble_avoid(phi, J, H, x, y, fixed_idx, fixed_val):
    """F = [phi; q_f - value; det(A) b - 1] and F_x, A = J[:, y] (eq. 6).

    The last row of F_x is ``[b tr(adj(A) dA/dq_k) ..., det(A)]``.  Returns
    (F, F_x, ok); ok is False when |det(A)| is too small for ``det * inv(A)`` (the
    caller then fills that row from the SVD adjugate).
    """
    ne, nq = J.shape
    nf = ne + fixed_idx.shape[0] + 1
    F = np.empty(nf)
    Fx = np.zeros((nf, nq + 1))
    _fill_common(F, Fx, phi, J, x, fixed_idx, fixed_val)
    A = np.empty((ne, ne))
    for i in range(ne):
        for j in range(ne):
            A[i, j] = J[i, y[j]]
    det = np.linalg.det(A)
    b = x[nq]
    F[nf - 1] = det * b - 1.0
    Fx[nf - 1, nq] = det
    ok = abs(det) > 1e-10
    if ok:
        adj = det * np.linalg.inv(A)
        for k in range(nq):
            acc = 0.0
            for a in range(ne):
                for c in range(ne):
                    acc += adj[c, a] * H[a, y[c], k]
            Fx[nf - 1, k] = b * acc
    return F, Fx, ok


@njit
def _assemble_plain(phi, J, x, fixed_idx, fixed_val):
    """F = [phi; q_f - value] and F_x (the C-space itself, no b)."""
    ne, nq = J.shape
    nf = ne + fixed_idx.shape[0]
    F = np.empty(nf)
    Fx = np.zeros((nf, nq))
    _fill_common(F, Fx, phi, J, x, fixed_idx, fixed_val)
    return F, Fx
