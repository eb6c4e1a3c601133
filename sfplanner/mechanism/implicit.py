"""A mechanism given by its loop-closure equations Phi(q) = 0 as Python callables.

This is the interface the planning engine consumes.  Any object with the same
attributes and methods (``nq``, ``ne``, ``actuated``, ``lower``, ``upper``,
``names``, ``periodic``, ``phi``, ``jacobian``, ``hessian``) can be planned on;
the Pinocchio layer (:mod:`sfplanner.mechanism.loader`, :mod:`sfplanner.mechanism.pinocchio_model`) provides one.
"""
from __future__ import annotations

import math
from typing import Callable, Iterable, Sequence

import numpy as np

from ..errors import MechanismError, NumericalError

ArrayFn = Callable[[np.ndarray], np.ndarray]

#: Step of the central finite differences used when no Jacobian is given.
FD_STEP_JACOBIAN = 1e-6
#: Step of the central finite differences of the Jacobian used when no Hessian is given.
FD_STEP_HESSIAN = 1e-5


def _finite(name: str, value: np.ndarray, q: np.ndarray) -> np.ndarray:
    # one reduction first: the sum is finite when every entry is (or, for entries near
    # the float limit, overflows: then look entry by entry)
    if math.isfinite(float(value.sum())) or np.all(np.isfinite(value)):
        return value
    raise NumericalError(
        f"the mechanism's {name} returned a non-finite value (NaN or inf) at q = "
        f"{np.array2string(np.asarray(q), precision=6)}"
    )


class ImplicitMechanism:
    """A closed-chain mechanism defined implicitly by ``Phi(q) = 0`` (paper eq. 1).

    Parameters
    ----------
    phi:
        Callable ``R^nq -> R^ne``: the loop-closure residual.
    actuated:
        Indices (or names, when ``names`` is given) of the actuated coordinates ``v``
        in ``q``.  The mechanism must be non-redundant: ``len(actuated) == nq - ne``.
    lower, upper:
        Bounds of ``q`` (length ``nq``); they define the domain D.  ``+-inf`` is allowed.
    jacobian:
        Optional callable ``q -> (ne, nq)`` array ``dPhi/dq``.  Default: central finite
        differences of ``phi`` with step :data:`FD_STEP_JACOBIAN`.
    hessian:
        Optional callable ``q -> (ne, nq, nq)`` array with ``H[i, j, k] = d^2 Phi_i /
        dq_j dq_k``.  Needed for the derivative of ``det(Phi_y)``.  Default: central
        finite differences of the Jacobian with step :data:`FD_STEP_HESSIAN`.
    names:
        Optional coordinate names (default ``q0, q1, ...``).
    periodic:
        Indices or names of angular coordinates (period 2 pi).  Their bounds may be
        infinite; when finite they are checked modulo 2 pi.
    evaluate:
        Optional fused callable ``(q, order) -> (phi, J, H)`` (at least ``order + 1``
        leading entries) computing the three in one call, for speed; it must agree with
        ``phi``/``jacobian``/``hessian`` (checked once, at the probe point).
    evaluate_into:
        Optional callable ``(q, params, phi, J, H) -> None`` that writes every entry of
        Phi (ne,), Phi_q (ne, nq) and Phi_qq (ne, nq, nq) into the given float arrays;
        ``params`` is ``evaluate_params``.  The engine's Newton loop (eq. 9) then evaluates
        into arrays it keeps, with no allocation: written as a ``numba.njit`` function this
        is the fastest way to give the equations.  When ``evaluate`` is not given it is
        derived from this one (so every evaluation shares its arithmetic).  Checked once
        against ``phi``/``jacobian``/``hessian`` at the probe point.
    evaluate_params:
        The constants passed to ``evaluate_into`` (a float array; default none).
    """

    def __init__(
        self,
        phi: ArrayFn,
        actuated: Sequence[int | str],
        lower: Sequence[float],
        upper: Sequence[float],
        jacobian: ArrayFn | None = None,
        hessian: Callable[[np.ndarray], np.ndarray] | None = None,
        names: Sequence[str] | None = None,
        periodic: Iterable[int | str] | None = None,
        evaluate: Callable[[np.ndarray, int], tuple] | None = None,
        evaluate_into: Callable | None = None,
        evaluate_params: Sequence[float] = (),
    ) -> None:
        if not callable(phi):
            raise MechanismError("phi must be a callable q -> Phi(q)")
        for label, fn in (("jacobian", jacobian), ("hessian", hessian)):
            if fn is not None and not callable(fn):
                raise MechanismError(f"{label} must be a callable or None")
        try:
            lo = np.asarray(lower, dtype=float).reshape(-1)
            hi = np.asarray(upper, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise MechanismError(f"lower/upper must be sequences of numbers: {exc}") from None
        if lo.shape != hi.shape or lo.size == 0:
            raise MechanismError(
                f"lower and upper must have the same non-zero length, got {lo.size} and {hi.size}"
            )
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            bad = [int(i) for i in np.nonzero(~(lo <= hi))[0]]
            raise MechanismError(f"bounds must satisfy lower <= upper; violated at coordinates {bad}")
        self.nq = int(lo.size)
        self.lower = lo
        self.upper = hi
        if names is None:
            names = [f"q{i}" for i in range(self.nq)]
        names = [str(n) for n in names]
        if len(names) != self.nq:
            raise MechanismError(f"names has {len(names)} entries, expected nq = {self.nq}")
        if len(set(names)) != len(names):
            raise MechanismError(f"coordinate names must be unique, got {names}")
        self.names: tuple[str, ...] = tuple(names)
        self._phi = phi
        self._jac = jacobian
        self._hess = hessian
        self.actuated = self.indices(actuated, "actuated")
        if len(set(self.actuated.tolist())) != self.actuated.size:
            raise MechanismError(f"actuated lists a coordinate twice: {list(actuated)}")
        self.periodic = self.indices(periodic or [], "periodic")

        # A probe point inside the bounds: the midpoint, a finite bound, or 0.
        both = np.isfinite(lo) & np.isfinite(hi)
        q0 = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi, 0.0))
        q0[both] = 0.5 * (lo[both] + hi[both])
        try:
            val = np.asarray(phi(q0), dtype=float).reshape(-1)
        except Exception as exc:  # the user's function failed: say where
            raise MechanismError(f"phi failed when called with q of length {self.nq}: {exc!r}") from exc
        self.ne = int(val.size)
        if self.ne == 0 or self.ne >= self.nq:
            raise MechanismError(
                f"phi returns {self.ne} equations for {self.nq} coordinates; need 0 < ne < nq"
            )
        d = self.nq - self.ne
        if self.actuated.size != d:
            raise MechanismError(
                f"the mechanism has mobility nq - ne = {d} but {self.actuated.size} actuated "
                f"coordinates were given ({[self.names[i] for i in self.actuated]}); only "
                "non-redundant actuation is supported: name exactly one actuator per degree of freedom"
            )
        if jacobian is not None:
            J = np.asarray(jacobian(q0), dtype=float)
            if J.shape != (self.ne, self.nq):
                raise MechanismError(f"jacobian returns shape {J.shape}, expected {(self.ne, self.nq)}")
        if hessian is not None:
            H = np.asarray(hessian(q0), dtype=float)
            if H.shape != (self.ne, self.nq, self.nq):
                raise MechanismError(
                    f"hessian returns shape {H.shape}, expected {(self.ne, self.nq, self.nq)}"
                )
        self._fused = None
        self.evaluate_into = None
        self.evaluate_params = np.zeros(0)
        probes = self._probes(q0, lo, hi)
        if evaluate_into is not None:
            self._check_evaluate_into(evaluate_into, evaluate_params, probes)
            if evaluate is None:
                evaluate = self._evaluate_from_into
        if evaluate is not None:
            if not callable(evaluate):
                raise MechanismError("evaluate must be a callable (q, order) -> (phi, J, H) or None")
            for qp, want in probes:
                try:
                    got = tuple(np.asarray(a, dtype=float) for a in evaluate(qp.copy(), 2)[:3])
                except Exception as exc:
                    raise MechanismError(f"evaluate failed when called with q of length {self.nq}: {exc!r}") from exc
                for name, a, b in zip(("phi", "jacobian", "hessian"), got, want):
                    if a.shape != b.shape or not np.allclose(a.reshape(b.shape), b, rtol=1e-9, atol=1e-9):
                        raise MechanismError(f"evaluate disagrees with {name} at the probe point q = {qp.tolist()}")
            self._fused = evaluate
        mask = np.ones(self.nq, dtype=bool)
        mask[self.actuated] = False
        #: Indices of the non-actuated coordinates y (the columns of Phi_y).
        self.unactuated = np.nonzero(mask)[0]

    def _probes(self, q0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list:
        """Points to check a fused evaluation at, with phi/jacobian/hessian there: q0, and a
        point off every axis inside the bounds (skipped where the functions fail or are not
        finite, e.g. outside their region of definition)."""
        k = np.arange(self.nq)
        frac = (-1.0) ** k * 0.11 * (1 + k % 3)  # in [-0.33, 0.33]: inside the bounds
        q1 = np.where(np.isfinite(lo) & np.isfinite(hi), q0 + frac * (hi - lo),
                      np.where(np.isfinite(lo), q0 + np.abs(frac), np.where(np.isfinite(hi), q0 - np.abs(frac),
                                                                              q0 + frac)))
        out = []
        for qp in (q0, q1):
            try:
                want = (self.phi(qp), self.jacobian(qp), self.hessian(qp))
            except Exception:  # noqa: BLE001 - not defined there (q0 already passed): check at q0 only
                continue
            out.append((np.array(qp, dtype=float), want))
        return out

    def _check_evaluate_into(self, fn, params, probes: list) -> None:
        if not callable(fn):
            raise MechanismError("evaluate_into must be a callable (q, params, phi, J, H) -> None")
        try:
            p = np.ascontiguousarray(np.asarray(params, dtype=float).reshape(-1))
        except (TypeError, ValueError) as exc:
            raise MechanismError(f"evaluate_params must be a sequence of numbers: {exc}") from None
        ne, nq = self.ne, self.nq
        for qp, want in probes:
            out = (np.full(ne, np.nan), np.full((ne, nq), np.nan), np.full((ne, nq, nq), np.nan))
            try:
                fn(qp.copy(), p, *out)
            except Exception as exc:  # typing errors of numba, or the function's own
                raise MechanismError(f"evaluate_into failed when called with q of length {nq}, params {p.tolist()}, "
                                     f"phi {out[0].shape}, J {out[1].shape}, H {out[2].shape}: {exc}") from None
            for name, a, b in zip(("phi", "jacobian", "hessian"), out, want):
                if not np.allclose(a, b, rtol=1e-9, atol=1e-9):  # an entry left unwritten stays NaN
                    raise MechanismError(f"evaluate_into disagrees with {name} at the probe point q = {qp.tolist()}"
                                         " (it must write every entry)")
        self.evaluate_into = fn
        self.evaluate_params = p

    def _evaluate_from_into(self, q: np.ndarray, order: int = 2) -> tuple[np.ndarray, ...]:
        """``evaluate`` through ``evaluate_into``, into fresh arrays."""
        ne, nq = self.ne, self.nq
        out = (np.empty(ne), np.empty((ne, nq)), np.empty((ne, nq, nq)))
        self.evaluate_into(np.ascontiguousarray(q, dtype=float), self.evaluate_params, *out)
        return out[: order + 1]

    # -- helpers -----------------------------------------------------------------
    def indices(self, items: Iterable[int | str], what: str) -> np.ndarray:
        """Map coordinate indices or names to an int array, with a clear error."""
        out = []
        for it in items:
            if isinstance(it, (str, np.str_)):
                if it not in self.names:
                    raise MechanismError(f"{what}: unknown coordinate name {it!r}; known: {list(self.names)}")
                out.append(self.names.index(str(it)))
            else:
                try:
                    k = int(it)
                except (TypeError, ValueError):
                    raise MechanismError(f"{what}: expected an index or a name, got {it!r}") from None
                if k != it or not 0 <= k < self.nq:
                    raise MechanismError(f"{what}: index {it!r} out of range 0..{self.nq - 1}")
                out.append(k)
        return np.asarray(out, dtype=int)

    # -- equations ---------------------------------------------------------------
    def phi(self, q: np.ndarray) -> np.ndarray:
        """Loop-closure residual Phi(q), shape (ne,)."""
        return _finite("phi", np.asarray(self._phi(q), dtype=float).reshape(-1), q)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Phi_q(q), shape (ne, nq)."""
        if self._jac is not None:
            return _finite("jacobian", np.asarray(self._jac(q), dtype=float), q)
        q = np.asarray(q, dtype=float)
        h = FD_STEP_JACOBIAN
        J = np.empty((self.ne, self.nq))
        for k in range(self.nq):
            e = np.zeros(self.nq)
            e[k] = h
            J[:, k] = (self.phi(q + e) - self.phi(q - e)) / (2 * h)
        return J

    def hessian(self, q: np.ndarray) -> np.ndarray:
        """Second derivatives, shape (ne, nq, nq): H[i, j, k] = d^2 Phi_i / dq_j dq_k."""
        if self._hess is not None:
            return _finite("hessian", np.asarray(self._hess(q), dtype=float), q)
        q = np.asarray(q, dtype=float)
        h = FD_STEP_HESSIAN
        H = np.empty((self.ne, self.nq, self.nq))
        for k in range(self.nq):
            e = np.zeros(self.nq)
            e[k] = h
            H[:, :, k] = (self.jacobian(q + e) - self.jacobian(q - e)) / (2 * h)
        return 0.5 * (H + H.transpose(0, 2, 1))

    def evaluate(self, q: np.ndarray, order: int = 1) -> tuple[np.ndarray, ...]:
        """``(phi,)``, ``(phi, J)`` or ``(phi, J, H)`` for ``order`` 0, 1 or 2.

        The fused entry point the engine calls in its inner loop.  Unlike :meth:`phi`,
        :meth:`jacobian` and :meth:`hessian` it does not check the values for NaN/inf:
        the engine's kernels do, and then call those methods to name the culprit.
        """
        if order not in (0, 1, 2):
            raise ValueError(f"evaluate: order must be 0, 1 or 2, got {order!r}")
        if self._fused is not None:
            out = self._fused(q, order)
            return out if len(out) == order + 1 else tuple(out[: order + 1])
        phi = self._phi(q)
        if order == 0:
            return (phi,)
        J = self._jac(q) if self._jac is not None else self.jacobian(q)
        if order == 1:
            return phi, J
        return phi, J, self._hess(q) if self._hess is not None else self.hessian(q)

    def __repr__(self) -> str:
        act = [self.names[i] for i in self.actuated]
        return f"ImplicitMechanism(nq={self.nq}, ne={self.ne}, actuated={act})"
