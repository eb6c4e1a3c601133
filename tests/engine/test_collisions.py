"""Collisions in the engine: D = bounds and clearance(q) >= 0 (the contract's optional ``clearance``),
with ImplicitMechanism(clearance=...): found paths stay clear at every point and chord midpoint (checked
here independently), a wall across the way is a no_path proof, a start in collision is refused, and
the clearance function's failures are named."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import sfplanner as sf


def _wavy(clearance=None):
    """q2 = 0.2 sin(q0) over [-2, 2]^3 (q2 unactuated, det(Phi_y) = 1: no singularity, b = 1)."""
    return sf.ImplicitMechanism(lambda q: np.array([q[2] - 0.2 * np.sin(q[0])]), [0, 1], [-2, -2, -2], [2, 2, 2],
                                jacobian=lambda q: np.array([[-0.2 * np.cos(q[0]), 0.0, 1.0]]),
                                hessian=lambda q: np.array([[[0.2 * np.sin(q[0]), 0, 0], [0, 0, 0], [0, 0, 0]]]),
                                clearance=clearance)


def _on(q0, q1):
    return np.array([q0, q1, 0.2 * np.sin(q0)])


def _disc(q):  # an obstacle of radius 0.5 at (q0, q1) = (0, 0)
    return float(np.hypot(q[0], q[1]) - 0.5)


def _mids(P):
    return 0.5 * (P[1:] + P[:-1])


@pytest.mark.parametrize("planner", ["astar", "rrt"])
def test_a_path_around_an_obstacle_is_found_and_clear_everywhere(planner):
    m = _wavy(_disc)
    res = sf.plan(m, _on(-1.5, 0.0), _on(1.5, 0.0), b_max=2, r=0.3, planner=planner, seed=1)
    assert res.status == "found", res.message
    P = res.path
    clear = np.hypot(np.vstack([P, _mids(P)])[:, 0], np.vstack([P, _mids(P)])[:, 1])
    assert clear.min() >= 0.5  # every point and chord midpoint outside the disc
    assert np.abs(P[:, 2] - 0.2 * np.sin(P[:, 0])).max() < 1e-8
    check = sf.verify_path(m, P, b_max=2)
    assert check["ok"] and check["collision_free"] and check["min_clearance"] >= 0.0
    # the obstacle changed the path: the straight line at q1 = 0 is 3.0 long and goes through the disc
    assert res.length > 3.0
    without = sf.plan(_wavy(), _on(-1.5, 0.0), _on(1.5, 0.0), b_max=2, r=0.3, planner=planner, seed=1)
    assert without.status == "found" and np.hypot(without.path[:, 0], without.path[:, 1]).min() < 0.5


def test_a_wall_across_the_domain_is_a_no_path_proof():
    m = _wavy(lambda q: abs(q[0]) - 0.2)  # no q0 in (-0.2, 0.2): the two halves are apart
    res = sf.plan(m, _on(-1.5, 0.0), _on(1.5, 0.0), b_max=2, r=0.3)
    assert res.status == "no_path", res.message
    assert res.n_failures == 0
    atlas = sf.build_atlas(m, _on(-1.5, 0.0), b_max=2, r=0.3)
    assert atlas.complete
    assert all(c[0] < 0.2 + 0.3 for c in np.asarray(atlas.centers))  # never beyond the wall
    assert atlas.manifold.n_collisions > 0


def test_a_start_or_goal_in_collision_is_refused():
    m = _wavy(_disc)
    with pytest.raises(sf.QueryError, match=r"start is outside the domain: in collision: clearance\(q\) = -0.4"):
        sf.plan(m, _on(0.1, 0.0), _on(1.5, 0.0), b_max=2, r=0.3)
    with pytest.raises(sf.QueryError, match="goal is outside the domain: in collision"):
        sf.plan(m, _on(-1.5, 0.0), _on(0.0, 0.3), b_max=2, r=0.3)


def test_an_atlas_with_collisions_saves_and_loads(tmp_path):
    m = _wavy(_disc)
    atlas = sf.build_atlas(m, _on(-1.5, 0.0), b_max=2, r=0.4)
    atlas.save(tmp_path / "c.atlas")
    back = sf.Atlas.load(tmp_path / "c.atlas", mechanism=m)
    assert len(back) == len(atlas)
    assert back.plan(_on(-1.5, 0.0), _on(1.5, 0.0)).status == "found"


def test_bad_clearance_functions_are_named():
    with pytest.raises(sf.MechanismError, match="clearance must be a callable"):
        _wavy(3.0)
    with pytest.raises(sf.MechanismError, match="clearance must return one finite number"):
        _wavy(lambda q: np.array([1.0, 2.0]))
    with pytest.raises(sf.MechanismError, match="clearance failed"):
        _wavy(lambda q: 1 / 0)

    def late(q):  # fine at construction, raises where the planner goes
        if q[0] > 0.5:
            raise RuntimeError("no geometry there")
        return 1.0

    with pytest.raises(sf.MechanismError, match=r"clearance.*no geometry there"):
        sf.plan(_wavy(late), _on(-1.5, 0.0), _on(1.5, 0.0), b_max=2, r=0.3)


def test_a_nan_clearance_is_never_a_proof():
    def holey(q):  # NaN in a band across the way: nothing can be said there
        return float("nan") if 0.5 < q[0] < 0.6 else 1.0

    res = sf.plan(_wavy(holey), _on(-1.5, 0.0), _on(1.5, 0.0), b_max=2, r=0.3)
    assert res.status == "inconclusive", res.message


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cx=st.floats(-1.0, 1.0), cy=st.floats(-1.5, 1.5), rad=st.floats(0.05, 0.9),
       planner=st.sampled_from(["astar", "rrt"]), r=st.floats(0.15, 0.6))
def test_no_found_path_ever_touches_a_random_obstacle(cx, cy, rad, planner, r):
    """Whatever the disc and the chart size: a found path is clear at every point and chord midpoint
    (checked here, not by the planner's code), no_path never (the disc cannot cut D), a start or goal
    inside the disc is refused."""
    def disc(q):
        return float(np.hypot(q[0] - cx, q[1] - cy) - rad)

    s, g = _on(-1.5, -0.2), _on(1.5, 0.3)
    m = _wavy(disc)
    if disc(s) < 0 or disc(g) < 0:
        with pytest.raises(sf.QueryError, match="in collision"):
            sf.plan(m, s, g, b_max=2, r=r, planner=planner, seed=3, time_limit=20)
        return
    res = sf.plan(m, s, g, b_max=2, r=r, planner=planner, seed=3, time_limit=20)
    assert res.status in ("found", "no_path", "budget_exhausted", "inconclusive"), res.status
    if res.status == "found":
        P = np.vstack([res.path, _mids(res.path)])
        assert (np.hypot(P[:, 0] - cx, P[:, 1] - cy) >= rad).all()
    # a disc of radius < 1 leaves a gap wider than 1 to a side of the 4-wide box: never a proof of no path
    assert res.status != "no_path", res.message


def test_collisions_hold_without_singularity_avoidance_and_with_a_fixed_coordinate():
    m = _wavy(_disc)
    res = sf.plan(m, _on(-1.5, 0.0), _on(1.5, 0.0), r=0.3, avoid_singularities=False)
    assert res.status == "found", res.message
    P = np.vstack([res.path, _mids(res.path)])
    assert np.hypot(P[:, 0], P[:, 1]).min() >= 0.5
    # q1 held at 0: the only way is straight through the disc, which D excludes: a proof of no path
    held = sf.plan(m, _on(-1.5, 0.0), _on(1.5, 0.0), b_max=2, r=0.3, fixed={"q1": 0.0})
    assert held.status == "no_path", held.message
