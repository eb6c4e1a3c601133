"""Matplotlib figures of an atlas, a path and the singularity-free workspace (extra ``plot``).

* :func:`plot_atlas` - the chart polygons projected on two coordinates, the path in green,
  charts colored by b / open-closed / in-out of the domain, and sampled singular points in
  red (the paper's Figs. 6, 8 and 11 left).
* :func:`plot_workspace` - the singularity-free workspace of an exhaustive atlas: the union
  of its charts projected on two coordinates (e.g. the platform's x, y).
* :func:`plot_snapshots` - the mechanism at several steps of the path (the paper's Fig. 12).
* :func:`sample_singular_points` - configurations on the forward-singularity locus
  ``det(Phi_y) = 0``, found by sampling (see its docstring for the method).

matplotlib is imported when a function is called, not when this module is imported.
Nothing here plans: the figures only show what a ``PlanResult``/``Atlas`` holds, plus the
singular points sampled from the mechanism's own equations.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .._newton import newton_held
from ..coords import index_of
from ..errors import QueryError
from ._common import (atlas_b, chart_vertices_ambient, coord_indices, in_b_units, result_columns, robust_range,
                      split_result_atlas)

#: Colors of the paper's figures.
PATH_COLOR = "#00a000"
SINGULAR_COLOR = "#e00000"
OPEN_EDGE, CLOSED_EDGE = "#d02020", "#2050c0"  # Fig. 6: open red, closed blue
IN_D_EDGE, OUT_D_EDGE = "#2050c0", "#d02020"  # Fig. 11: blue inside D, red outside


def _plt():
    try:
        import matplotlib.pyplot as plt  # falls back to the Agg backend without a display
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("sfplanner's plots need matplotlib: pip install 'sfplanner[plot]'") from exc
    return plt


# --------------------------------------------------------------------------------------
# polygons of the charts
# --------------------------------------------------------------------------------------
def _order_convex(P: np.ndarray) -> np.ndarray:
    """Vertices of a convex polygon in counter-clockwise order (2-D points)."""
    c = P.mean(axis=0)
    return P[np.argsort(np.arctan2(P[:, 1] - c[1], P[:, 0] - c[0]))]


def chart_polygon(atlas: Any, i: int, idx: Sequence[int], centers: np.ndarray | None = None) -> np.ndarray | None:
    """Chart i's polytope projected on coordinates ``idx`` (x-space indices) as a closed polygon
    (K, 2), or None when it has no vertices.  For d = 2 the polygon's vertex order is taken in
    the tangent plane (the exact image of the polygon); otherwise it is the 2-D convex hull of
    the projected vertices."""
    V = np.asarray(atlas.polytope_vertices(i), dtype=float)
    if V.size == 0:
        return None
    X = chart_vertices_ambient(atlas, i, centers)[:, list(idx)]
    if V.shape[1] == 2:
        c = V.mean(axis=0)
        order = np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]))
        return X[order]
    if V.shape[1] == 1:
        return X[np.argsort(V[:, 0])]
    try:
        from scipy.spatial import ConvexHull

        hull = ConvexHull(X)
        return X[hull.vertices]
    except Exception:  # degenerate projection (flat chart): keep the extreme points
        return _order_convex(X)


def _set_limits(ax, polys, had_data: bool) -> None:
    """Fit the axes to the polygons (4 % margin); on axes that already held data, only grow."""
    if not polys:
        return
    allpts = np.concatenate(polys)
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    pad = 0.04 * np.where(hi > lo, hi - lo, 1.0)
    lo, hi = lo - pad, hi + pad
    if had_data:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        lo = np.minimum(lo, [x0, y0])
        hi = np.maximum(hi, [x1, y1])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])


def _default_coords(names: Sequence[str], k: int = 2, fixed: Sequence[str] = ()) -> tuple[str, ...]:
    """The last ``k`` q names that are not held fixed (a fixed coordinate is a constant: a flat axis)."""
    q_names = [n for n in names if n != "b" and n not in fixed]
    if len(q_names) < k:
        raise QueryError(f"need {k} coordinates to plot, the atlas has {list(names)}")
    return tuple(q_names[-k:])


def _atlas_of(obj: Any):
    result, atlas = split_result_atlas(obj)
    if atlas is None:
        raise QueryError(
            "no atlas to plot: the result has atlas=None (pass the Atlas, or a PlanResult that keeps its atlas)"
        )
    return result, atlas


# --------------------------------------------------------------------------------------
# singular points
# --------------------------------------------------------------------------------------
class _NotFinite(Exception):
    """Phi is not finite at a Newton iterate (the sample is dropped)."""


def _newton(mech, q, held, max_iter=30):
    """Minimum-norm Newton onto Phi(q) = 0 with the ``held`` coordinates fixed
    (:func:`sfplanner._newton.newton_held`, its default tolerance); None if it fails (not
    converged within ``max_iter`` steps and max |Phi| >= 1e-7 there, or Phi not finite)."""

    def evaluate(z, order):
        phi = np.asarray(mech.phi(z), dtype=float)
        if not np.all(np.isfinite(phi)):
            raise _NotFinite
        return phi, np.asarray(mech.jacobian(z), dtype=float)

    try:
        q, _, ok = newton_held(evaluate, np.array(q, dtype=float), np.nonzero(~held)[0], max_iter=max_iter,
                               strict=True)
    except (_NotFinite, np.linalg.LinAlgError):
        return None
    if ok:
        return q
    phi = np.asarray(mech.phi(q), dtype=float)
    return q if np.all(np.isfinite(phi)) and np.max(np.abs(phi)) < 1e-7 else None


def _det_y(mech, q) -> float:
    J = np.asarray(mech.jacobian(q), dtype=float)
    return float(np.linalg.det(J[:, np.asarray(mech.unactuated, dtype=int)]))


def sample_singular_points(
    mech: Any,
    n: int = 1500,
    *,
    lower: Sequence[float] | None = None,
    upper: Sequence[float] | None = None,
    fixed: dict | None = None,
    neighbors: int = 8,
    bisections: int = 10,
    seed: int = 0,
) -> np.ndarray:
    """Sample configurations on the forward-singularity locus ``det(Phi_y) = 0``.

    Method (simple, and only an illustration of the locus, not a certified one):

    1. draw ``n`` uniform points in the box ``[lower, upper]`` (default: the mechanism's
       bounds, one turn for unbounded periodic angles), with the coordinates in ``fixed``
       (name or index -> value) held;
    2. project each on ``Phi(q) = 0`` by minimum-norm Newton steps (non-converged ones and
       ones leaving the box by more than its size are dropped);
    3. link every projected point to its ``neighbors`` nearest others (distances scaled by
       the box), and for each linked pair whose ``det(Phi_y)`` changes sign, bisect the
       segment ``bisections`` times, projecting every midpoint back on ``Phi = 0``;
    4. keep the bisection results whose bracket became short (the sign change was local, not
       a jump between distant sheets of the C-space).

    Returns an array (K, nq) of configurations (K may be 0).
    """
    nq = int(mech.nq)
    lo = np.asarray(mech.lower if lower is None else lower, dtype=float).copy()
    hi = np.asarray(mech.upper if upper is None else upper, dtype=float).copy()
    if lo.shape != (nq,) or hi.shape != (nq,):
        raise QueryError(f"lower/upper must have {nq} entries")
    periodic = np.asarray(getattr(mech, "periodic", []), dtype=int).reshape(-1)
    for i in periodic:  # angles: one turn
        if lower is None and not np.isfinite(lo[i]):
            lo[i] = -np.pi
        if upper is None and not np.isfinite(hi[i]):
            hi[i] = np.pi
    held = np.zeros(nq, dtype=bool)
    vals = np.zeros(nq)
    for k, v in (fixed or {}).items():
        i = index_of(mech.names, k, "sample_singular_points: fixed")
        held[i], vals[i] = True, float(v)
    bad = ~(np.isfinite(lo) & np.isfinite(hi)) & ~held
    if np.any(bad):
        raise QueryError(
            f"the sampling box is unbounded in {[mech.names[i] for i in np.nonzero(bad)[0]]}: give lower/upper"
        )
    lo[held], hi[held] = vals[held], vals[held]
    scale = np.where(hi > lo, hi - lo, 1.0)
    rng = np.random.default_rng(seed)
    pts, dets = [], []
    for _ in range(int(n)):
        q = lo + rng.random(nq) * (hi - lo)
        q = _newton(mech, q, held)
        if q is None or np.any(np.abs((q - 0.5 * (lo + hi)) / scale) > 1.0):
            continue
        pts.append(q)
        dets.append(_det_y(mech, q))
    if len(pts) < 2:
        return np.zeros((0, nq))
    P = np.array(pts)
    D = np.array(dets)
    from scipy.spatial import cKDTree

    Z = P / scale
    tree = cKDTree(Z)
    k = min(neighbors + 1, len(P))
    dist, nb = tree.query(Z, k=k)
    typical = float(np.median(dist[:, 1:])) if k > 1 else 1.0
    out = []
    seen = set()
    for a in range(len(P)):
        for j in range(1, k):
            b = int(nb[a, j])
            if (b, a) in seen or np.sign(D[a]) == np.sign(D[b]) or dist[a, j] > 3 * typical:
                continue
            seen.add((a, b))
            qa, qb, da = P[a], P[b], D[a]
            ok = True
            for _ in range(bisections):
                qm = _newton(mech, 0.5 * (qa + qb), held)
                if qm is None:
                    ok = False
                    break
                dm = _det_y(mech, qm)
                if np.sign(dm) == np.sign(da):
                    qa, da = qm, dm
                else:
                    qb = qm
            if ok and np.linalg.norm((qa - qb) / scale) < 0.05 * dist[a, j] + 1e-9:
                qm = _newton(mech, 0.5 * (qa + qb), held)
                out.append(qa if qm is None else qm)
    return np.array(out) if out else np.zeros((0, nq))


def _singular_for_atlas(mech, atlas, n, seed):
    """Sample singular points in the q-box spanned by the atlas (10 % margin), holding the
    coordinates that are constant over the atlas (e.g. theta fixed by the query)."""
    names = tuple(atlas.coordinate_names)
    C = np.asarray(atlas.centers, dtype=float)
    qidx = coord_indices(names, list(mech.names))
    Q = C[:, qidx]
    lo, hi = Q.min(axis=0), Q.max(axis=0)
    span = hi - lo
    fixed = {i: float(lo[i]) for i in range(len(lo)) if span[i] <= 1e-9 * max(1.0, abs(lo[i]))}
    margin = 0.1 * np.where(span > 0, span, 0.0)
    lo2 = np.maximum(lo - margin, np.asarray(mech.lower, dtype=float))
    hi2 = np.minimum(hi + margin, np.asarray(mech.upper, dtype=float))
    return sample_singular_points(mech, n, lower=lo2, upper=hi2, fixed=fixed, seed=seed)


# --------------------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------------------
def plot_atlas(
    atlas_or_result: Any,
    coords: Sequence[str] | None = None,
    *,
    ax=None,
    color_by: str | None = None,
    result: Any = None,
    mech: Any = None,
    singular: bool | np.ndarray | None = None,
    n_singular: int = 1500,
    show_path: bool = True,
    show_centers: bool = False,
    max_charts: int = 50_000,
    b_range: tuple[float, float] | None = None,
    colorbar: bool = True,
    title: str | None = None,
    seed: int = 0,
):
    """Draw an atlas's charts projected on two coordinates, with the path and singularities.

    Parameters
    ----------
    atlas_or_result:
        An ``Atlas``, or a ``PlanResult`` whose ``atlas`` is drawn and whose path is drawn in green.
    coords:
        Two coordinate names of the atlas (``"b"`` allowed), e.g. ``("q2", "q3")`` for the
        paper's Fig. 8 or ``("x", "y")`` for Fig. 11 left.  Default: the last two q names that
        are not fixed (``("x", "y")`` for the 3-RRR with ``fixed={"theta": 0}``).
    color_by:
        ``"b"`` (faces colored by the b of the chart center, with a colorbar; the default when the
        atlas avoids singularities), ``"open"`` (white faces, red edges for open charts, blue for
        closed, as Fig. 6), ``"domain"`` (white faces, blue edges inside D, red outside, as
        Fig. 11), or ``"none"`` (light blue faces, as Fig. 8).
    result:
        A ``PlanResult`` whose path to draw when ``atlas_or_result`` is an Atlas.
    mech, singular, n_singular:
        Singular points (red dots) are drawn when ``singular`` is True, or an array (K, nq) of
        configurations; by default (None) they are sampled with :func:`sample_singular_points`
        (``n_singular`` samples in the atlas's q-box) whenever a mechanism is known: ``mech``,
        or the atlas's ``mechanism`` attribute.
    show_centers:
        Also draw the chart centers as dots.
    max_charts:
        Draw at most this many charts (evenly subsampled beyond).

    Returns the matplotlib Axes; the chart polygons are ``ax.sfplanner_charts`` (a
    PolyCollection), the path line ``ax.sfplanner_path`` and the singular points
    ``ax.sfplanner_singular`` (None when not drawn).
    """
    plt = _plt()
    from matplotlib.collections import PolyCollection

    res, atlas = _atlas_of(atlas_or_result)
    res = result if result is not None else res
    names = tuple(atlas.coordinate_names)
    man = getattr(atlas, "manifold", None)
    fixed = [names[int(k)] for k in getattr(man, "fixed_idx", ())]
    coords = _default_coords(names, fixed=fixed) if coords is None else tuple(coords)
    if len(coords) != 2:
        raise QueryError(f"coords must name two coordinates, got {coords}")
    idx = coord_indices(names, coords)
    b = atlas_b(atlas)
    if color_by is None:
        color_by = "b" if b is not None else "open"
    if color_by not in ("b", "open", "domain", "none"):
        raise QueryError(f"color_by must be 'b', 'open', 'domain' or 'none', got {color_by!r}")
    if color_by == "b" and b is None:
        raise QueryError("color_by='b' needs an atlas that avoids singularities (with a 'b' coordinate)")
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 5.6))
    had_data = ax.has_data()
    centers = np.asarray(atlas.centers, dtype=float)
    M = len(centers)
    sel = np.arange(M) if M <= max_charts else np.unique(np.linspace(0, M - 1, max_charts).astype(int))
    polys, keep = [], []
    for i in sel:
        P = chart_polygon(atlas, int(i), idx, centers)
        if P is not None and len(P) >= 2:
            polys.append(P)
            keep.append(int(i))
    keep = np.asarray(keep, dtype=int)
    coll = PolyCollection(polys, closed=True, linewidths=0.4)
    if color_by == "b":
        vmin, vmax = b_range if b_range is not None else robust_range(b[keep] if len(keep) else b)
        coll.set_array(b[keep])
        coll.set_cmap("viridis")
        coll.set_clim(vmin, vmax)
        coll.set_edgecolor("k")
        coll.set_linewidth(0.15)
    elif color_by == "open":
        is_open = np.asarray(atlas.is_open, dtype=bool)[keep]
        coll.set_facecolor("white")
        coll.set_edgecolor([OPEN_EDGE if o else CLOSED_EDGE for o in is_open])
    elif color_by == "domain":
        in_d = np.asarray(atlas.in_domain, dtype=bool)[keep]
        coll.set_facecolor("white")
        coll.set_edgecolor([IN_D_EDGE if o else OUT_D_EDGE for o in in_d])
    else:
        coll.set_facecolor("#c8d8f0")
        coll.set_edgecolor("#2050c0")
    ax.add_collection(coll)
    ax.sfplanner_charts = coll
    if color_by == "b" and colorbar:
        ax.figure.colorbar(coll, ax=ax, label="b = 1 / det(Phi_y)", shrink=0.85)
    if show_centers:
        C = in_b_units(atlas, centers[keep])[:, idx]
        ax.plot(C[:, 0], C[:, 1], ".", ms=2, color="k", zorder=3)

    # singular points
    ax.sfplanner_singular = None
    if mech is None:
        mech = getattr(atlas, "mechanism", None)
    pts = None
    if isinstance(singular, np.ndarray):
        pts = singular
    elif singular or (singular is None and mech is not None and hasattr(mech, "unactuated")):
        if mech is None:
            raise QueryError("singular=True needs the mechanism: pass mech=...")
        pts = _singular_for_atlas(mech, atlas, n_singular, seed)
    if pts is not None:
        qnames = tuple(mech.names) if mech is not None else tuple(n for n in names if n != "b")
        cols = []
        for c in coords:
            if c == "b":
                cols.append(np.full(len(pts), np.nan))  # b is infinite on the locus
            else:
                cols.append(np.asarray(pts)[:, coord_indices(qnames, [c], "mechanism")[0]] if len(pts) else [])
        (line,) = ax.plot(cols[0], cols[1], ".", ms=2.5, color=SINGULAR_COLOR, zorder=4, label="singular (sampled)")
        ax.sfplanner_singular = line

    # the path
    ax.sfplanner_path = None
    if show_path and res is not None and getattr(res, "path", None) is not None and len(res.path):
        xy = result_columns(res, coords)
        (line,) = ax.plot(xy[:, 0], xy[:, 1], "-", color=PATH_COLOR, lw=2.2, zorder=5, label="path")
        ax.plot(xy[0, 0], xy[0, 1], "o", color=PATH_COLOR, ms=6, zorder=6)
        ax.plot(xy[-1, 0], xy[-1, 1], "s", color=PATH_COLOR, ms=6, zorder=6)
        ax.sfplanner_path = line

    _set_limits(ax, polys, had_data)
    ax.set_xlabel(coords[0])
    ax.set_ylabel(coords[1])
    if title is not None:
        ax.set_title(title)
    return ax


def plot_workspace(
    atlas_or_result: Any,
    coords: Sequence[str] = ("x", "y"),
    *,
    ax=None,
    color: str = "0.72",
    in_domain_only: bool = True,
    show_path: bool = True,
    result: Any = None,
    title: str | None = None,
):
    """The singularity-free workspace of an (exhaustive) atlas projected on two coordinates.

    Every chart's polytope is mapped to the x-space and projected on ``coords`` (default the
    platform position ``("x", "y")``); the union of these polygons, filled in ``color``, is the
    part of the plane reachable without crossing a singularity from the atlas's start (when the
    atlas is exhaustive, i.e. built by ``sf.build_atlas`` to completion).  Charts whose center
    is outside the domain D are left out unless ``in_domain_only=False``.  A result's path is
    drawn in green.  Returns the Axes (``ax.sfplanner_charts`` is the PolyCollection).
    """
    plt = _plt()
    from matplotlib.collections import PolyCollection

    res, atlas = _atlas_of(atlas_or_result)
    res = result if result is not None else res
    names = tuple(atlas.coordinate_names)
    coords = tuple(coords)
    if len(coords) != 2:
        raise QueryError(f"coords must name two coordinates, got {coords}")
    idx = coord_indices(names, coords)
    if ax is None:
        _, ax = plt.subplots(figsize=(6.0, 5.6))
    had_data = ax.has_data()
    centers = np.asarray(atlas.centers, dtype=float)
    M = len(centers)
    inside = np.asarray(atlas.in_domain, dtype=bool) if in_domain_only else np.ones(M, dtype=bool)
    polys = []
    for i in np.nonzero(inside)[0]:
        P = chart_polygon(atlas, int(i), idx, centers)
        if P is not None and len(P) >= 3:
            polys.append(P)
    # the same color for faces and edges closes the hairline gaps between neighbouring charts
    coll = PolyCollection(polys, closed=True, facecolor=color, edgecolor=color, linewidths=0.6)
    ax.add_collection(coll)
    ax.sfplanner_charts = coll
    ax.sfplanner_path = None
    if show_path and res is not None and getattr(res, "path", None) is not None and len(res.path):
        xy = result_columns(res, coords)
        (ax.sfplanner_path,) = ax.plot(xy[:, 0], xy[:, 1], "-", color=PATH_COLOR, lw=2.0, zorder=5)
    _set_limits(ax, polys, had_data)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(coords[0])
    ax.set_ylabel(coords[1])
    if title is not None:
        ax.set_title(title)
    return ax


def _stick_segments(mech, q):
    """The stick figure at q, in world coordinates: segments from each joint frame to where its
    child joints are mounted and to its attached frames (rigid in the body, as in the meshcat
    stick figure; a prismatic joint's travel is not a segment), the origins of the joints that
    are not prismatic, the frame
    positions by name, and per body the points (>= 3) spanning its plate (e.g. a platform)."""
    import pinocchio as pin

    model = mech.pin_model
    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(mech.to_pinocchio(q), dtype=float))
    pin.updateFramePlacements(model, data)
    origins = np.array([data.oMi[j].translation for j in range(model.njoints)])
    attached: dict[int, list[np.ndarray]] = {j: [] for j in range(model.njoints)}
    for c in range(1, model.njoints):
        local = np.asarray(model.jointPlacements[c].translation)
        if np.linalg.norm(local) > 1e-9:
            attached[int(model.parents[c])].append(data.oMi[int(model.parents[c])].act(local))
    frames = {}
    for k, f in enumerate(model.frames):
        x = np.array(data.oMf[k].translation)
        frames.setdefault(f.name, x)
        if f.type in (pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT) and f.parentJoint > 0:
            if np.linalg.norm(x - origins[f.parentJoint]) > 1e-9:
                attached[int(f.parentJoint)].append(x)
    segs, plates = [], []
    for j in range(1, model.njoints):
        pts = []
        for x in attached[j]:
            if not any(np.linalg.norm(x - y) < 1e-9 for y in pts):
                pts.append(x)
                segs.append((origins[j], x))
        if len(pts) >= 2:
            plates.append(np.array([origins[j]] + pts))
    revolute = [j for j in range(1, model.njoints)
                if not (model.joints[j].shortname().startswith("JointModelP")
                        and model.joints[j].shortname() != "JointModelPlanar")]
    return segs, origins[revolute] if revolute else np.zeros((0, 3)), frames, plates


def plot_snapshots(
    mech: Any,
    result: Any,
    n: int = 9,
    *,
    plane: Sequence[str] = ("x", "y"),
    ncols: int = 3,
    frame: str | None = None,
    panel_size: float = 3.2,
    title: str | None = None,
):
    """The mechanism at ``n`` steps of the path, one panel each, like the paper's Fig. 12.

    Needs a Pinocchio-backed mechanism (``pin_model``, ``to_pinocchio``).  Each panel draws the
    stick figure (segments between joint frames) projected on the world ``plane`` (two of
    "x", "y", "z"), the joints as dots, the trace of ``frame`` (default as in
    :func:`~sfplanner.viz.meshcat_scene.default_frame`) over the whole path in green and its
    current point.  Panels are labelled (a), (b), ... and share their limits.  Returns the Figure.
    """
    plt = _plt()
    from .meshcat_scene import default_frame, keyframe_times, is_pinocchio_mechanism

    if not is_pinocchio_mechanism(mech):
        raise QueryError("plot_snapshots needs a Pinocchio-backed mechanism (sf.load_mechanism); "
                         "for an ImplicitMechanism use plot_atlas or export_html")
    path = np.asarray(result.path, dtype=float)
    if path.ndim != 2 or len(path) == 0:
        raise QueryError(f"the result has no path to draw (status {getattr(result, 'status', '?')!r})")
    axes_idx = {"x": 0, "y": 1, "z": 2}
    if len(plane) != 2 or any(a not in axes_idx for a in plane):
        raise QueryError(f"plane must be two of 'x', 'y', 'z', got {tuple(plane)}")
    ia, ib = axes_idx[plane[0]], axes_idx[plane[1]]
    if frame is None:
        frame = default_frame(mech.pin_model)
    n = max(1, min(int(n), len(path)))
    t = keyframe_times(path, 1.0) if len(path) > 1 else np.zeros(1)
    picks = [int(np.argmin(np.abs(t - s))) for s in np.linspace(0.0, t[-1], n)]
    trace = np.array([_stick_segments(mech, q)[2][frame] for q in path]) if frame else None
    nrows = int(np.ceil(n / ncols))
    fig, axs = plt.subplots(nrows, min(ncols, n), figsize=(panel_size * min(ncols, n), panel_size * nrows),
                            squeeze=False, sharex=True, sharey=True)
    for k, ax in enumerate(axs.flat):
        if k >= n:
            ax.set_axis_off()
            continue
        segs, joints, frames, plates = _stick_segments(mech, path[picks[k]])
        for P in plates:
            P2 = P[:, [ia, ib]]
            if np.ptp(P2, axis=0).min() > 1e-9:
                ax.fill(*_order_convex(P2).T, color="#e07b00", alpha=0.25, lw=0)
        if trace is not None:
            ax.plot(trace[:, ia], trace[:, ib], "-", color=PATH_COLOR, lw=1.2, alpha=0.8)
            ax.plot(frames[frame][ia], frames[frame][ib], "o", color=PATH_COLOR, ms=5)
        for a, b in segs:
            ax.plot([a[ia], b[ia]], [a[ib], b[ib]], "-", color="#e07b00", lw=2.0, solid_capstyle="round")
        ax.plot(joints[:, ia], joints[:, ib], ".", color="#303030", ms=5)
        ax.set_title(f"({chr(ord('a') + k)})  s = {t[picks[k]]:.2f}", fontsize=9)
        ax.tick_params(labelsize=7)
    # shared, equal-aspect limits: every joint and the trace, with a margin
    pts = [np.array([_stick_segments(mech, path[i])[1][:, [ia, ib]] for i in picks]).reshape(-1, 2)]
    if trace is not None:
        pts.append(trace[:, [ia, ib]])
    P = np.concatenate(pts)
    lo, hi = P.min(axis=0), P.max(axis=0)
    c, half = 0.5 * (lo + hi), 0.55 * max(float((hi - lo).max()), 1e-6)
    axs.flat[0].set_xlim(c[0] - half, c[0] + half)
    axs.flat[0].set_ylim(c[1] - half, c[1] + half)
    for ax in list(axs.flat)[:n]:
        ax.set_aspect("equal", adjustable="box")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.sfplanner_axes = [ax for ax in axs.flat][:n]
    return fig
