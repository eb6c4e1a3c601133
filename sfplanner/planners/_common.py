"""What the planners beside the A* share: turning a dense path into a verified PlanResult."""
from __future__ import annotations

import math
import time

import numpy as np

from ..manifold import Manifold
from ..path import PlanResult, assemble, shortcut, verify_path


def path_problems(man: Manifold, pts: list[np.ndarray], x_s: np.ndarray, x_g: np.ndarray, step: float) -> list[str]:
    """Why a dense path in x-space is not acceptable (empty: it is).

    The mechanism's own phi and jacobian at every point (:func:`~sfplanner.path.verify_path`:
    |Phi| <= 1e-7, the sign of det(Phi_y) constant, |b| <= b_max, fixed coordinates held), every
    point inside D, b = 1/det(Phi_y) where b is a coordinate, consecutive points at most
    ``step`` apart, the ends at the start and the goal (modulo 2 pi).
    """
    out: list[str] = []
    if len(pts) < 2:
        return ["fewer than two points"]
    X = np.asarray(pts, dtype=float)
    q = X[:, : man.nq]
    fixed = {int(k): float(v) for k, v in zip(man.fixed_idx, man.fixed_val)}
    rep = verify_path(man.mech, q, b_max=man.b_max if man.avoid else None, fixed=fixed)
    if not rep["ok"]:
        out.append(f"verify_path: {rep}")
    bad = [k for k in range(len(X)) if not man.in_domain(X[k])]
    if bad:
        out.append(f"{len(bad)} points outside D, first: {man.domain_violation(X[bad[0]])}")
    if man.avoid:
        y = man.y
        det = np.array([np.linalg.det(np.asarray(man.mech.jacobian(x[: man.nq]))[:, y]) for x in X])
        err = float(np.max(np.abs(man.b_of(X) * det - 1.0)))
        if not err <= 1e-6:
            out.append(f"b * det(Phi_y) - 1 reaches {err:.3g}")
    gaps = np.linalg.norm(man.diff(X[1:], X[:-1]), axis=1)
    if not float(gaps.max()) <= step * (1 + 1e-9):
        out.append(f"a gap of {float(gaps.max()):.3g} > path_step = {step:.3g}")
    if man.distance(X[0], x_s) > 1e-9 or man.distance(X[-1], x_g) > 1e-9:
        out.append("the path does not end at the start and the goal")
    return out


def finish(man: Manifold, pts: list[np.ndarray], *, x_s: np.ndarray, x_g: np.ndarray, step: float, r: float,
           epsilon: float, smooth: bool) -> tuple[list[np.ndarray] | None, dict]:
    """The dense path ``pts`` (x-space, start to goal) shortcut on M (``smooth``) and checked by
    :func:`path_problems`; the shortcut one when it passes, else the given one when it passes,
    else None.  Returns (points, info) with info ``{"shortcut", "length_before", "problems"}``."""
    info: dict = {"shortcut": False, "length_before": _length(man, pts), "problems": []}
    candidates = []
    if smooth and len(pts) > 2:
        short = shortcut(man, list(pts), step, tol=1e-12, max_iter=30, eps=epsilon,
                         coarse_step=max(step, min(4 * step, r)), min_span=4, sweeps=2)
        candidates.append((short, True))
    candidates.append((list(pts), False))
    for cand, is_short in candidates:
        why = path_problems(man, cand, x_s, x_g, step)
        if not why:
            info["shortcut"] = is_short
            return cand, info
        info["problems"].extend(why)
    return None, info


def _length(man: Manifold, pts: list[np.ndarray]) -> float:
    if len(pts) < 2:
        return 0.0
    X = np.asarray(pts)
    return float(np.linalg.norm(man.diff(X[1:], X[:-1]), axis=1).sum())


def result(man: Manifold, pts: list[np.ndarray], *, x_s: np.ndarray, message: str, n_charts: int, t0: float,
           params: dict, stats: dict, atlas=None) -> PlanResult:
    """A "found" PlanResult for a checked dense path (periodic coordinates unwrapped from the start)."""
    q, b, length = assemble(man, pts, x_s[: man.nq].copy())
    return PlanResult(status="found", path=q, b=b, length=length, n_charts=n_charts,
                      seconds=time.perf_counter() - t0, message=message, names=tuple(man.mech.names),
                      atlas=atlas, parameters=params, stats=stats)


def empty(man: Manifold, status: str, message: str, *, n_charts: int, t0: float, params: dict,
          stats: dict, atlas=None) -> PlanResult:
    return PlanResult(status=status, path=np.zeros((0, man.nq)), b=np.zeros(0), length=math.nan,
                      n_charts=n_charts, seconds=time.perf_counter() - t0, message=message,
                      names=tuple(man.mech.names), atlas=atlas, parameters=params, stats=stats)
