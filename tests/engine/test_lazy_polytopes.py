"""Lazy polytopes (atlases of d >= LAZY_FROM_D): the vertices a chart gets when first asked are those
of eager cuts, a chart released closed stays closed, and "no_path" stays a proof."""
import numpy as np
import pytest

from scipy.spatial import HalfspaceIntersection

import sfplanner as sf
from sfplanner.atlas import atlas as atlas_mod, polytope

from tests.implicit_models import Q_G, Q_S, det_y_sinusoid, make_sinusoid

B_MAX = 12.0


def _build(mech, q, monkeypatch, tiny: bool = False, **kw):
    with monkeypatch.context() as m:
        m.setattr(atlas_mod, "LAZY_FROM_D", 1)
        if tiny:  # a store that must grow at every step: the kernels stop and resume
            m.setattr(polytope, "SPARE_FACES", 0)
            m.setattr(atlas_mod, "PolytopeStore", lambda d, r: polytope.PolytopeStore(d, r, capacity=1))
        return sf.build_atlas(mech, q, **kw)


def _same_sets(a, b, tol=1e-7):
    near = lambda p, q: all(np.min(np.linalg.norm(q - v, axis=1)) < tol for v in p)  # noqa: E731
    return near(a, b) and near(b, a)


def _exact(p, d):
    """The polytope's vertices are the intersection of its faces (Qhull), each on at least d of them."""
    V, N, o = p.vertices, p.normals, p.offsets
    slack = V @ N.T - o
    assert np.all(slack <= 1e-9) and np.all((np.abs(slack) <= 1e-7).sum(axis=1) >= d)
    hi = HalfspaceIntersection(np.hstack([N, -o[:, None]]), np.zeros(d))
    assert _same_sets(V, hi.intersections)


@pytest.mark.parametrize("d", [2, 3, 4, 5])
def test_a_lazy_polytope_gets_the_vertices_of_eager_cuts(d):
    """Cuts recorded on a lazy polytope and replayed (nearest planes first) give the polytope the same
    cuts made eagerly in arrival order give: the same vertices, exact (Qhull); a polytope released
    closed stays closed and answers so without its vertices."""
    rng = np.random.default_rng(d)
    r = 1.0
    store = polytope.PolytopeStore(d, r, capacity=1)
    p = store.slot()
    assert polytope.add_lazy(store.arrays, p, store.box) == polytope.CHANGED
    lazy, eager = polytope.Polytope._view(store, p), polytope.Polytope(d, r)
    assert not lazy.has_vertices()
    for _ in range(8 * d):
        c = rng.normal(size=d)
        c *= rng.uniform(0.5, 1.9) / np.linalg.norm(c)
        while True:
            code = polytope.push_cut(store.arrays, p, c, float(c @ c), 7)
            if code <= polytope.CHANGED:
                break
            store.grow(code)
        eager.cut_by_ball(c, owner=7)
    assert not lazy.has_vertices()
    assert lazy.is_open() == eager.is_open()  # (asking materializes it; released again if closed)
    assert _same_sets(lazy.vertices, eager.vertices) and lazy.has_vertices()  # (reading materializes it)
    _exact(lazy, d)
    # close it (cut by a ring of near balls), release it: closed at once, exact when read again
    for c in np.vstack([np.eye(d), -np.eye(d), rng.normal(size=(12 * d, d))]):
        lazy.cut_by_ball(0.6 * r * c / np.linalg.norm(c))
    if not lazy.is_open():
        store.release(p)
        assert not lazy.has_vertices() and not lazy.is_open() and lazy.outside_direction() is None
        lazy.cut_by_ball(np.full(d, 0.3))  # (cutting it materializes it first)
        assert lazy.has_vertices() and not lazy.is_open()
        _exact(lazy, d)
    else:
        with pytest.raises(ValueError, match="open"):
            store.release(p)


@pytest.mark.parametrize("tiny", [False, True])
def test_exhaustive_lazy_atlas_is_complete_and_exact(monkeypatch, tiny):
    """An exhaustive build on lazy polytopes (the threshold lowered to d = 2) ends complete: every chart
    closed, each polytope exact when read; a store that must grow at every step gives the same atlas
    bit for bit (the kernels stop and resume)."""
    mech = make_sinusoid()
    kw = dict(b_max=12, r=0.5, epsilon=0.25)
    atlas = _build(mech, [0.0, 4.33, -0.38], monkeypatch, tiny=tiny, **kw)
    assert atlas.lazy and atlas.complete and len(atlas) > 50
    assert not any(c.is_open() for c in atlas.charts)
    for c in atlas.charts[::5]:
        _exact(c.polytope, 2)
    if tiny:
        ref = _build(mech, [0.0, 4.33, -0.38], monkeypatch, **kw)
        assert len(ref) == len(atlas)
        np.testing.assert_array_equal(ref.centers, atlas.centers)
        for a, b in zip(ref.charts, atlas.charts):
            assert a.neighbors == b.neighbors
            np.testing.assert_array_equal(a.polytope.vertices, b.polytope.vertices)
            np.testing.assert_array_equal(a.polytope.offsets, b.polytope.offsets)


def test_lazy_in_four_dimensions_under_a_chart_budget():
    """At d = 4 (the Stewart platform with roll and pitch held; the default threshold makes it lazy),
    an atlas stopped by max_charts: charts never asked have no vertices; reading any polytope gives an
    exact one; the charts the build closed (released) are closed when read; each chart's faces come
    from charts it is linked to."""
    from sfplanner import stewart

    mech = stewart.gough_stewart()
    q = stewart.query("stewart_4dof", mech)
    kw = dict(b_max=q["b_max"], r=q["r"], epsilon=q["epsilon"], fixed=q["fixed"], max_charts=120)
    assert atlas_mod.LAZY_FROM_D <= 4
    atlas = sf.build_atlas(mech, q["q_start"], **kw)
    assert atlas.lazy and atlas.status == "budget_exhausted"
    released = [c for c in atlas.charts if atlas.polytopes.is_known_closed(c.polytope.index)]
    assert released and not all(c.polytope.has_vertices() for c in atlas.charts)
    for i, c in enumerate(atlas.charts):
        p = c.polytope
        _exact(p, 4)
        assert set(p.owners[8:].tolist()) <= set(c.neighbors)
    assert all(not c.polytope.is_open() and c.polytope.max_norm2() <= 0.3 ** 2 * (1 + 1e-6) for c in released)


def test_no_path_stays_a_proof_and_found_stays_verified_with_lazy_polytopes(monkeypatch):
    """A* on lazy polytopes exhausts the component only after every chart it reached was
    materialized and closed: the sinusoid's other component is still no_path; the paper's query (Fig. 8)
    is still found, its path verified independently."""
    mech = make_sinusoid()
    goal = np.array([0.5 * np.cos(0.5), 1.0, 1.0])
    assert det_y_sinusoid(goal)[0] > 0 and det_y_sinusoid(Q_S)[0] > 0
    monkeypatch.setattr(atlas_mod, "LAZY_FROM_D", 1)
    res = sf.plan(mech, Q_S, goal, b_max=B_MAX, r=0.25, epsilon=0.25)
    assert res.status == "no_path", res.message
    atlas = res.atlas
    # every chart reachable from the start's (chart 0) got its vertices and is closed
    seen, todo = {0}, [0]
    while todo:
        for k in atlas.charts[todo.pop()].neighbors:
            if k not in seen and atlas.charts[k].in_domain:
                seen.add(k)
                todo.append(k)
    assert atlas.lazy and len(seen) > 100
    for k in seen:  # extracted, hence materialized, expanded until closed, and released closed
        c = atlas.charts[k]
        assert c.failed or atlas.polytopes.is_known_closed(c.polytope.index), k
        assert not c.polytope.is_open() and c.polytope.max_norm2() <= 0.25 ** 2 * (1 + 1e-6)
    found = sf.plan(mech, Q_S, Q_G, b_max=B_MAX)
    assert found.found, found.message
    assert sf.verify_path(mech, found.path, b_max=B_MAX)["ok"]
    assert not all(c.polytope.has_vertices() for c in found.atlas.charts)  # A* left some lazy
