"""Helpers shared by the meshcat scene, the HTML export and the plots.

Nothing here plans anything: it only reads what a ``PlanResult`` / ``Atlas``
(or an object with the same attributes) already holds.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..coords import indices_of
from ..errors import QueryError


def split_result_atlas(obj: Any):
    """Accept a PlanResult-like or an Atlas-like object; return ``(result, atlas)``."""
    if obj is None:
        return None, None
    if hasattr(obj, "centers") and hasattr(obj, "coordinate_names"):
        return None, obj
    if hasattr(obj, "path") and hasattr(obj, "names"):
        return obj, getattr(obj, "atlas", None)
    raise QueryError(
        f"expected a PlanResult (with .path and .names) or an Atlas (with .centers and "
        f".coordinate_names), got {type(obj).__name__}"
    )


def result_path(result: Any) -> np.ndarray:
    """The result's path as a float array (N, nq); empty (0, nq) when there is none."""
    names = tuple(result.names)
    path = getattr(result, "path", None)
    if path is None:
        return np.zeros((0, len(names)))
    path = np.asarray(path, dtype=float)
    if path.size == 0:
        return np.zeros((0, len(names)))
    if path.ndim != 2 or path.shape[1] != len(names):
        raise QueryError(
            f"result.path has shape {path.shape}, expected (N, {len(names)}) for names {names}"
        )
    return path


def result_columns(result: Any, coords: Sequence[str]) -> np.ndarray:
    """Columns ``coords`` of the result's path; ``"b"`` reads ``result.b``. Shape (N, len(coords))."""
    names = tuple(result.names)
    path = result_path(result)
    cols = []
    for c in coords:
        if c in names:
            cols.append(path[:, names.index(c)])
        elif c == "b":
            b = getattr(result, "b", None)
            b = np.full(len(path), np.nan) if b is None else np.asarray(b, dtype=float).reshape(-1)
            if b.size != len(path):
                raise QueryError(f"result.b has {b.size} entries but the path has {len(path)} points")
            cols.append(b)
        else:
            raise QueryError(f"unknown coordinate {c!r}; the result has {list(names) + ['b']}")
    return np.stack(cols, axis=1) if cols else np.zeros((len(path), 0))


def coord_indices(names: Sequence[str], coords: Sequence[str], what: str = "atlas") -> list[int]:
    names = tuple(names)
    for c in coords:
        if c not in names:
            raise QueryError(f"unknown coordinate {c!r}; the {what} has {list(names)}")
    return indices_of(names, coords, what)


def b_scale_of(atlas: Any) -> float:
    """The atlas's b_scale (its x-space holds b / b_scale; 1 for the paper's x = [q, b])."""
    return float(getattr(getattr(atlas, "manifold", None), "b_scale", 1.0))


def in_b_units(atlas: Any, X: np.ndarray) -> np.ndarray:
    """Points of the atlas's x-space (..., nx) with their b column in units of b (a copy)."""
    X = np.array(X, dtype=float)
    names = tuple(atlas.coordinate_names)
    s = b_scale_of(atlas)
    if "b" in names and s != 1.0:
        X[..., names.index("b")] *= s
    return X


def atlas_b(atlas: Any) -> np.ndarray | None:
    """The b column of the atlas centers (in units of b), or None when the atlas does not avoid
    singularities."""
    names = tuple(atlas.coordinate_names)
    if "b" not in names:
        return None
    return np.asarray(atlas.centers, dtype=float)[:, names.index("b")] * b_scale_of(atlas)


def chart_vertices_ambient(atlas: Any, i: int, centers: np.ndarray | None = None) -> np.ndarray:
    """Vertices of chart i's polytope mapped to the x-space: centers[i] + basis(i) @ v, with b in
    units of b (:func:`in_b_units`). Shape (V, nx).

    Pass ``centers`` (``np.asarray(atlas.centers)``, read once) when looping over charts: an
    atlas may build that array anew at every access."""
    if centers is None:
        centers = np.asarray(atlas.centers, dtype=float)
    V = np.asarray(atlas.polytope_vertices(i), dtype=float)
    if V.size == 0:
        return np.zeros((0, centers.shape[1]))
    B = np.asarray(atlas.basis(i), dtype=float)
    return in_b_units(atlas, centers[i][None, :] + V @ B.T)


def robust_range(values: np.ndarray, lo_pct: float = 2.0, hi_pct: float = 98.0) -> tuple[float, float]:
    """Percentile range of the finite values (b explodes near singularities); never empty."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return 0.0, 1.0
    lo, hi = np.percentile(v, [lo_pct, hi_pct])
    if not hi > lo:
        lo, hi = float(v.min()), float(v.max())
    if not hi > lo:
        lo, hi = lo - 0.5, hi + 0.5
    return float(lo), float(hi)


# A small perceptually ordered colormap (dark blue -> teal -> yellow), numpy only, so that the
# HTML export does not need matplotlib.
_CMAP = np.array(
    [
        [0.267, 0.005, 0.329],
        [0.230, 0.322, 0.546],
        [0.128, 0.567, 0.551],
        [0.369, 0.789, 0.383],
        [0.993, 0.906, 0.144],
    ]
)


def colormap(values: np.ndarray, vmin: float, vmax: float) -> np.ndarray:
    """RGB colors in [0, 1] (N, 3) for values; NaN maps to grey."""
    v = np.asarray(values, dtype=float)
    t = np.clip((v - vmin) / (vmax - vmin if vmax > vmin else 1.0), 0.0, 1.0)
    x = t * (len(_CMAP) - 1)
    k = np.clip(np.floor(x).astype(int), 0, len(_CMAP) - 2)
    f = (x - k)[:, None]
    rgb = (1 - f) * _CMAP[k] + f * _CMAP[k + 1]
    rgb[~np.isfinite(v)] = 0.6
    return rgb
