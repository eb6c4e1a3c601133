"""Assembling configurations and checking the loop equations: rank, redundant rows, Newton.

These functions work on any ``evaluate(q, order)`` (the engine interface) and know nothing of
Pinocchio: sampling a configuration in the domain D, the default guess, the rows that are
identically zero (redundant) or can never vanish, dependent rows (pivoted QR), and the
minimum-norm Newton iteration onto ``Phi(q) = 0`` with some coordinates held.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .spec import error

TWO_PI = 2.0 * math.pi
#: A loop row whose value and gradient stay below this at random configurations is identically zero.
ZERO_ROW_TOL = 1e-10
#: Relative tolerance of the numerical rank of Phi_q (times max(1, max |Phi_q|)).
RANK_RTOL = 1e-9

Evaluate = Callable[[np.ndarray, int], tuple[np.ndarray, ...]]


def random_q(lower: np.ndarray, upper: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A uniform sample of D; an unbounded side is replaced by a 2 pi wide interval."""
    lo = np.where(np.isfinite(lower), lower, np.minimum(-math.pi, upper - TWO_PI))
    hi = np.where(np.isfinite(upper), upper, np.maximum(math.pi, lo + TWO_PI))
    return rng.uniform(lo, hi)


def default_guess(lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """Mid-range where both bounds are finite, 0 clipped into D elsewhere and for periodic coordinates."""
    lo, hi = lower, upper
    with np.errstate(invalid="ignore"):
        mid = 0.5 * (lo + hi)
    mid = np.where(np.isfinite(lo) & np.isfinite(hi), mid, 0.0)
    mid = np.where(np.isfinite(lo) & ~np.isfinite(hi), np.maximum(lo, 0.0), mid)
    mid = np.where(~np.isfinite(lo) & np.isfinite(hi), np.minimum(hi, 0.0), mid)
    return np.where(np.isin(np.arange(lo.size), periodic), np.clip(0.0, lo, hi), mid)


def numerical_rank(J: np.ndarray) -> int:
    """Rank of J with the tolerance RANK_RTOL * max(1, max |J|)."""
    return int(np.linalg.matrix_rank(J, tol=RANK_RTOL * max(1.0, float(np.abs(J).max(initial=0.0)))))


def dependent_rows(J: np.ndarray, rank: int) -> list[int]:
    """Rows of J left out of a basis of its row space by pivoted QR (sorted)."""
    from scipy.linalg import qr

    _, _, piv = qr(J.T, pivoting=True, mode="economic")
    return sorted(int(i) for i in piv[rank:])


def identically_zero_rows(vals: np.ndarray, jacs: np.ndarray, row_info: Sequence[tuple[int, str]],
                          loops: Sequence, source: str | Path) -> dict[str, list[str]]:
    """Rows whose value and gradient vanish at every sample: {loop name: [components]}.

    ``vals`` (ns, ne) and ``jacs`` (ns, ne, nq) are Phi and Phi_q at the samples.  A row with zero
    gradient but a non-zero value can never close: a :class:`MechanismError` naming the loop.
    """
    zero_grad = np.all(np.abs(jacs) < ZERO_ROW_TOL, axis=(0, 2))
    zero_val = np.all(np.abs(vals) < ZERO_ROW_TOL, axis=0)
    drop: dict[str, list[str]] = {}
    for i, (li, comp) in enumerate(row_info):
        lp = loops[li]
        if zero_grad[i] and not zero_val[i]:
            raise error(source, f"{lp.field}", f"loop {lp.name!r}: component {comp!r} does not depend on any "
                        f"joint and is {vals[0, i]:+.3g}, so the loop can never close",
                        "check the frames of the loop, and any 'locked' values (they must keep the loop "
                        "closable)")
        if zero_grad[i] and zero_val[i]:
            drop.setdefault(lp.name, []).append(comp)
    return drop


def newton(evaluate: Evaluate, q: np.ndarray, held: np.ndarray, *, tol: float,
           max_iter: int) -> tuple[np.ndarray, float, bool]:
    """Minimum-norm Newton onto Phi(q) = 0 moving the coordinates not ``held`` (nq bool).

    Steps are capped at 0.5 in max-norm.  Returns ``(q, max |Phi|, converged)``; ``q`` is updated
    in place.
    """
    free = np.nonzero(~held)[0]
    res = math.inf
    for _ in range(max_iter):
        phi, J = evaluate(q, 1)
        res = float(np.abs(phi).max())
        if res < tol:
            return q, res, True
        dq, *_ = np.linalg.lstsq(J[:, free], -phi, rcond=None)
        step = float(np.abs(dq).max())
        if step > 0.5:
            dq *= 0.5 / step
        q[free] += dq
    return q, res, False
