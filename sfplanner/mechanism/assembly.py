"""Assembling configurations and checking the loop equations: rank, redundant rows, Newton.

These functions work on any ``evaluate(q, order)`` (the engine interface) and know nothing of
Pinocchio: sampling a configuration in the domain D, the default guess, the rows that are
identically zero (redundant) or can never vanish, dependent rows (pivoted QR), and the
minimum-norm Newton iteration onto ``Phi(q) = 0`` with some coordinates held.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, NamedTuple, Sequence

import numpy as np

from .._newton import NEWTON_TOL, newton_held
from ..coords import TWO_PI
from .spec import error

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
    return newton_held(evaluate, q, np.nonzero(~held)[0], tol=tol, max_iter=max_iter, max_step=0.5, strict=True)


#: Random starts of the assembly at load time when no home is given.
ASSEMBLY_STARTS = 8
#: Perturbations of an assembled home (radians/metres, uniform in +-this) used for the local rank.
HOME_PERTURBATION = 0.05
HOME_PERTURBATIONS = 3
#: Newton tolerance (max |Phi|) and iteration cap of the assembly at load time.
ASSEMBLY_TOL = NEWTON_TOL  # the options' Newton tolerance (one source)
ASSEMBLY_MAX_ITER = 60


def assembled_samples(evaluate: Evaluate, nq: int, sample: Callable[[np.random.Generator], np.ndarray],
                      rng: np.random.Generator, home_guess: np.ndarray | None,
                      periodic: np.ndarray) -> list[np.ndarray]:
    """Configurations on Phi = 0 for taking the rank of Phi_q where the loops are closed.

    With ``home_guess``: Newton (nothing held) from it, then from HOME_PERTURBATIONS perturbations
    of the assembled home (the rank near home).  Without: from ASSEMBLY_STARTS samples of D.
    Returns the converged configurations (possibly none).
    """
    held = np.zeros(nq, dtype=bool)
    out: list[np.ndarray] = []
    if home_guess is not None:
        q, _, ok = newton(evaluate, np.array(home_guess, dtype=float), held, tol=ASSEMBLY_TOL,
                          max_iter=ASSEMBLY_MAX_ITER)
        if not ok:
            return out
        out.append(q.copy())
        starts = [q + rng.uniform(-HOME_PERTURBATION, HOME_PERTURBATION, nq) for _ in range(HOME_PERTURBATIONS)]
    else:
        starts = [sample(rng) for _ in range(ASSEMBLY_STARTS)]
    for q0 in starts:
        q, _, ok = newton(evaluate, q0, held, tol=ASSEMBLY_TOL, max_iter=ASSEMBLY_MAX_ITER)
        if ok:
            out.append(q.copy())
    return out


#: Restarts (random values of the free coordinates in D) when complete() is asked for a working mode.
MODE_ATTEMPTS = 32


def into_domain(q: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                periodic: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Shift periodic coordinates by multiples of 2 pi into [lower, upper] where they are outside;
    returns the new q and the indices still outside D."""
    q = np.array(q, dtype=float)
    for k in periodic:
        if q[k] < lower[k] or q[k] > upper[k]:
            base = lower[k] if np.isfinite(lower[k]) else upper[k] - TWO_PI
            if np.isfinite(base):
                q[k] = base + (q[k] - base) % TWO_PI
    outside = [k for k in range(q.size) if not lower[k] <= q[k] <= upper[k]]
    return q, outside


class Assembly(NamedTuple):
    """An assembled configuration and what it is: ``q`` (nq,), ``mode`` = sign of det(Phi_y)
    (+1, -1, or 0 on a forward singularity), ``det_phi_y``, and ``outside`` = names of the
    coordinates outside the domain D (empty if inside)."""

    q: np.ndarray
    mode: int
    det_phi_y: float
    outside: tuple[str, ...]
