"""The paper's queries live in one table (sfplanner.paper.QUERIES) that the demos and the figures
read; each entry is what the paper says (Sec. IV-A, Fig. 8; Sec. IV-B, Figs. 11, 12)."""
import math

import numpy as np

from sfplanner import demos, paper
from sfplanner.mechanism.threerrr import working_mode


def test_the_table_holds_the_papers_queries():
    Q = paper.QUERIES
    assert list(Q) == list(demos.DEMOS) == ["sinusoid", "3rrr-fixed-orientation", "3rrr-mode-change"]
    s = Q["sinusoid"]
    assert (s.start, s.goal, s.options["b_max"], s.options["r"]) == ((0.0, 4.33, -0.38), (0.0, -4.33, -0.38), 12.0, 0.25)
    assert paper.SINUSOID_QUERY == {"q_start": [0.0, 4.33, -0.38], "q_goal": [0.0, -4.33, -0.38], "b_max": 12.0,
                                    "r": 0.25, "epsilon": 0.25}
    f, m = Q["3rrr-fixed-orientation"], Q["3rrr-mode-change"]
    assert f.start[:2] == (0.4, -0.6) and f.goal[:2] == (1.4, 1.5) and f.options["fixed"] == {"theta": 0.0}
    assert m.start == (-0.3, -0.9, 0.0, "+--") and m.goal == (0.5, 1.9, -math.pi / 2, "-+-")
    assert f.options["b_max"] == m.options["b_max"] == 3.333 and (f.options["r"], m.options["r"]) == (0.2, 0.3)


def test_the_configurations_are_the_poses_and_modes_given():
    for name in ("3rrr-fixed-orientation", "3rrr-mode-change"):
        q = paper.QUERIES[name]
        mech = q.load_mechanism()
        qs, qg = q.configurations(mech)
        for pose, conf in ((q.start, qs), (q.goal, qg)):
            assert np.linalg.norm(mech.phi(conf)) < 1e-9
            x, y, th = (conf[mech.names.index(n)] for n in ("x", "y", "theta"))
            np.testing.assert_allclose([x, y, th], pose[:3], atol=1e-9)
            assert working_mode(conf, mech) == tuple(1 if c == "+" else -1 for c in pose[3])


def test_the_demos_plan_the_tables_entry(monkeypatch):
    q = paper.QUERIES["sinusoid"]
    monkeypatch.setitem(paper.QUERIES, "sinusoid", paper.Query(q.name, q.title, q.mechanism, q.start, q.goal,
                                                               {**q.options, "r": 0.5}))
    _, res = demos.run("sinusoid")
    assert res.status == "found" and res.parameters["r"] == 0.5
