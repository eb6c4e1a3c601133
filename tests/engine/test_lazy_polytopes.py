"""Lazy polytopes (atlases of d >= LAZY_FROM_D): the vertices a chart gets when first asked are those
of eager cuts, the chart graph keeps every eager edge, and "no_path" stays a proof."""
import numpy as np
import pytest

import sfplanner as sf
from sfplanner.atlas import atlas as atlas_mod, polytope

from tests.implicit_models import Q_G, Q_S, det_y_sinusoid, make_sinusoid

B_MAX = 12.0


def _build(mech, q, lazy: bool, monkeypatch, tiny: bool = False, **kw):
    with monkeypatch.context() as m:
        m.setattr(atlas_mod, "LAZY_FROM_D", 1 if lazy else 99)
        if tiny:  # a store that must grow at every step: the kernels stop and resume
            m.setattr(polytope, "SPARE_FACES", 0)
            m.setattr(atlas_mod, "PolytopeStore", lambda d, r: polytope.PolytopeStore(d, r, capacity=1))
        return sf.build_atlas(mech, q, **kw)


def _same_polytopes_more_links(eager, lazy):
    assert len(lazy) == len(eager) and lazy.status == eager.status
    np.testing.assert_array_equal(lazy.centers, eager.centers)
    n_more = 0
    for a, b in zip(eager.charts, lazy.charts):
        assert set(a.neighbors) <= set(b.neighbors)
        n_more += len(set(b.neighbors) - set(a.neighbors))
        pa, pb = a.polytope, b.polytope
        np.testing.assert_array_equal(pb.vertices, pa.vertices)
        np.testing.assert_array_equal(pb.normals, pa.normals)
        np.testing.assert_array_equal(pb.offsets, pa.offsets)
        np.testing.assert_array_equal(pb.owners, pa.owners)
        np.testing.assert_array_equal(pb.masks[:, 0], pa.masks[:, 0])
    return n_more


@pytest.mark.parametrize("tiny", [False, True])
def test_exhaustive_lazy_atlas_has_the_eager_polytopes_and_a_superset_of_links(monkeypatch, tiny):
    """An exhaustive build expands in creation order whatever the links, so lazy and eager atlases
    have the same charts; every lazy polytope, materialized by the build's open test or on reading,
    is bit for bit the eager one (same vertices, faces, owners, incidences)."""
    mech = make_sinusoid()
    kw = dict(b_max=12, r=0.5, epsilon=0.25)
    eager = _build(mech, [0.0, 4.33, -0.38], False, monkeypatch, **kw)
    lazy = _build(mech, [0.0, 4.33, -0.38], True, monkeypatch, tiny=tiny, **kw)
    assert lazy.lazy and not eager.lazy and eager.complete
    _same_polytopes_more_links(eager, lazy)


def test_lazy_in_four_dimensions_under_a_chart_budget(monkeypatch):
    """The same at d = 4 (the Stewart platform with roll and pitch held; the default threshold makes
    this atlas lazy), for an atlas stopped by max_charts: only the charts the build reached are
    materialized, and reading the others gives the eager polytopes too."""
    from sfplanner import stewart

    mech = stewart.gough_stewart()
    q = stewart.query("stewart_4dof", mech)
    kw = dict(b_max=q["b_max"], r=q["r"], epsilon=q["epsilon"], fixed=q["fixed"], max_charts=120)
    assert atlas_mod.LAZY_FROM_D <= 4
    lazy = sf.build_atlas(mech, q["q_start"], **kw)
    assert lazy.lazy and lazy.status == "budget_exhausted"
    assert not all(c.polytope.has_vertices() for c in lazy.charts)  # some were never asked
    eager = _build(mech, q["q_start"], False, monkeypatch, **kw)
    assert _same_polytopes_more_links(eager, lazy) >= 0
    assert all(c.polytope.has_vertices() for c in lazy.charts)  # reading materialized them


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
    assert all(atlas.charts[k].polytope.has_vertices() and not atlas.charts[k].is_open() for k in seen)
    found = sf.plan(mech, Q_S, Q_G, b_max=B_MAX)
    assert found.found, found.message
    assert sf.verify_path(mech, found.path, b_max=B_MAX)["ok"]
    assert not all(c.polytope.has_vertices() for c in found.atlas.charts)  # A* left some lazy
