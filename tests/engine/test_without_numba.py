"""The package works as plain Python (numba's JIT disabled) and gives the same plan."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

import sfplanner as sf
from sfplanner.paper import SINUSOID_QUERY as Q, sinusoid

SCRIPT = """
import json, sfplanner as sf
from sfplanner.paper import SINUSOID_QUERY as Q, sinusoid
r = sf.plan(sinusoid(), Q["q_start"], Q["q_goal"], b_max=Q["b_max"], r=0.5)
print(json.dumps({"status": r.status, "charts": r.n_charts, "path": r.path.tolist(), "b": r.b.tolist()}))
"""


def test_plain_python_kernels_give_the_same_plan():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-c", SCRIPT], env=env,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    plain = json.loads(out.stdout.strip().splitlines()[-1])
    jit = sf.plan(sinusoid(), Q["q_start"], Q["q_goal"], b_max=Q["b_max"], r=0.5)
    assert plain["status"] == jit.status == "found"
    assert plain["charts"] == jit.n_charts
    np.testing.assert_allclose(np.array(plain["path"]), jit.path, atol=1e-8)
    np.testing.assert_allclose(np.array(plain["b"]), jit.b, atol=1e-8)
