"""One home for name-to-index lookup and angle wrapping (sfplanner/coords.py)."""
import math

import numpy as np
import pytest

import sfplanner as sf
from sfplanner import paper
from sfplanner.coords import TWO_PI, index_of, indices_of, wrap, wrap_columns, wrap_diff

NAMES = ("q1", "q2", "q3")


def test_index_of_names_and_indices():
    assert [index_of(NAMES, k, "fixed") for k in ("q1", "q3", 1, np.int64(2))] == [0, 2, 1, 2]
    assert indices_of(NAMES, ["q2", 0], "coords") == [1, 0]
    for key, msg in (("q9", "fixed: unknown coordinate 'q9'; known: ['q1', 'q2', 'q3']"),
                     (3, "fixed: coordinate index 3 out of range 0..2"), (-1, "out of range"),
                     (True, "out of range"), (1.5, "out of range"), (None, "expected a coordinate index or name")):
        with pytest.raises(sf.QueryError, match=msg.replace("[", r"\[").replace("]", r"\]")):
            index_of(NAMES, key, "fixed")
    with pytest.raises(sf.MechanismError):
        index_of(NAMES, "zz", "bounds", error=sf.MechanismError)


def test_wrap_is_the_nearest_turn():
    d = np.array([0.0, math.pi - 1e-9, -math.pi + 1e-9, 3 * math.pi / 2, -7.0, 20.0])
    w = wrap(d)
    assert np.all(np.abs(w) <= math.pi) and np.allclose(np.cos(w), np.cos(d)) and np.allclose(np.sin(w), np.sin(d))
    assert wrap(2 * math.pi) == 0.0
    # the kernels' wrap is the same formula, bit for bit, and leaves non-periodic differences alone
    assert [wrap_diff(float(v), TWO_PI) for v in d] == wrap(d).tolist()
    assert [wrap_diff(float(v), 0.0) for v in d] == d.tolist()
    D = np.stack([d, d])
    wrap_columns(D, np.array([1, 3], dtype=np.int64))
    assert D[:, [1, 3]].tolist() == [wrap(d[[1, 3]]).tolist()] * 2
    assert D[:, [0, 2, 4, 5]].tolist() == [d[[0, 2, 4, 5]].tolist()] * 2


def test_verify_path_names_an_unknown_fixed_coordinate():
    mech = paper.sinusoid()
    path = np.array([[0.5, 0.0, 0.0]])
    with pytest.raises(sf.QueryError, match="unknown coordinate 'q7'"):  # was a bare ValueError from list.index
        sf.verify_path(mech, path, fixed={"q7": 0.0})
    with pytest.raises(sf.QueryError, match="unknown coordinate 'q7'"):
        sf.plan(mech, paper.SINUSOID_QUERY["q_start"], paper.SINUSOID_QUERY["q_goal"], b_max=12, fixed={"q7": 0.0})


def test_newton_held_moves_only_the_free_coordinates():
    from sfplanner._newton import newton_held, two_norm

    def circle(q, order):  # Phi = x^2 + y^2 - 1
        return np.array([q[0] ** 2 + q[1] ** 2 - 1.0]), np.array([[2 * q[0], 2 * q[1]]])

    q, res, ok = newton_held(circle, np.array([0.6, 2.0]), [1], tol=1e-12, max_iter=30)
    assert ok and res <= 1e-12 and q[0] == 0.6 and abs(q[1] - 0.8) < 1e-12
    # a step cap of 0.1 needs more iterations than 3
    q, res, ok = newton_held(circle, np.array([0.6, 2.0]), [1], tol=1e-12, max_iter=3, max_step=0.1, norm=two_norm)
    assert not ok and abs(q[1] - 1.7) < 1e-12 and res > 0.1
    # strict: a residual equal to tol is not converged
    assert newton_held(circle, np.array([0.0, 1.0]), [1], tol=0.0, max_iter=1, strict=True)[1:] == (0.0, False)
    assert newton_held(circle, np.array([0.0, 1.0]), [1], tol=0.0, max_iter=1)[1:] == (0.0, True)


def test_every_name_lookup_names_the_known_names():
    """The lookups that had their own copy (one raised a bare ValueError from list.index) now
    raise sfplanner's error naming the key and the valid names."""
    from sfplanner.viz.plots import sample_singular_points

    mech = paper.sinusoid()
    with pytest.raises(sf.QueryError, match=r"fixed: unknown coordinate 'q7'; known: \['q1', 'q2', 'q3'\]"):
        sample_singular_points(mech, n=10, fixed={"q7": 0.0})
    with pytest.raises(sf.MechanismError, match=r"periodic: coordinate index 5 out of range 0..2"):
        sf.ImplicitMechanism(mech.phi, [0, 1], mech.lower, mech.upper, jacobian=mech.jacobian, periodic=[5])
