"""How the kernels run (sfplanner/_jit.py): compiled when the cache is warm, uncompiled with a
background warm-up when it is cold, and compile time reported apart from planning time."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sfplanner import _jit
from sfplanner.path import PlanResult

ROOT = Path(__file__).resolve().parents[2]
PROBE = ("import sys, sfplanner as sf\n"
         "from sfplanner import _jit, paper\n"
         "from sfplanner.atlas import polytope\n"
         "print(_jit.MODE, hasattr(polytope.equal_ball_cut, 'py_func'))\n")


def _probe(cache: Path, mode: str = "auto"):
    env = dict(os.environ, SFPLANNER_JIT=mode, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    env.pop("NUMBA_DISABLE_JIT", None)
    return subprocess.run([sys.executable, "-c", PROBE], env=env, cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


def test_a_warm_cache_runs_compiled(tmp_path):
    (tmp_path / f"sfplanner-kernels-{_jit.cache_key()}.ok").write_text("warm")
    r = _probe(tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["compile", "True"] and "background" not in r.stderr


def test_a_cold_cache_runs_uncompiled_while_a_warm_up_compiles(tmp_path):
    r = _probe(tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["python", "False"]
    assert "compiling kernels in the background, first run only" in r.stderr
    lock = tmp_path / f"sfplanner-kernels-{_jit.cache_key()}.lock"
    assert lock.is_file()
    pid = int(lock.read_text())
    try:
        # a second process meanwhile does not start another warm-up
        again = _probe(tmp_path)
        assert again.stdout.split() == ["python", "False"] and "still being compiled" in again.stderr
        assert int(lock.read_text()) == pid
    finally:
        try:
            os.kill(pid, signal.SIGTERM)  # the warm-up this test started (a full one takes a minute)
        except ProcessLookupError:
            pass
    deadline = time.time() + 30
    while time.time() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)


def test_modes_can_be_forced(tmp_path):
    r = _probe(tmp_path, "python")
    assert r.stdout.split() == ["python", "False"] and "background" not in r.stderr
    assert not list(tmp_path.iterdir())  # no warm-up started
    (tmp_path / f"sfplanner-kernels-{_jit.cache_key()}.lock").write_text("0")  # as if one ran: none starts
    r = _probe(tmp_path, "nonsense")
    assert "SFPLANNER_JIT='nonsense' is not one of auto, compile, python" in r.stderr


def test_compile_time_is_reported_apart():
    def fake_plan(compile_for: float) -> PlanResult:
        _jit._compiled[0] += compile_for  # as the numba listener does during a compilation
        return PlanResult(status="no_path", path=np.zeros((0, 3)), b=np.zeros(0), length=np.nan,
                          n_charts=1, seconds=3.0, message="")

    timed = _jit.excluding_compile_time(fake_plan)
    res = timed(2.0)
    assert res.seconds == pytest.approx(1.0) and res.compile_seconds == pytest.approx(2.0)
    assert res.to_dict()["compile_seconds"] == pytest.approx(2.0)
    res = timed(0.0)
    assert res.seconds == 3.0 and res.compile_seconds == 0.0


@pytest.mark.skipif(_jit.MODE != "compile", reason="the suite runs with SFPLANNER_JIT=compile (tests/conftest.py)")
def test_the_listener_counts_a_real_compilation():
    import numba

    @numba.njit  # not cached: compiles here
    def add(a, b):
        return a + b * 2.0

    c0 = _jit.compile_seconds()
    assert add(1.0, 2.0) == 5.0
    assert _jit.compile_seconds() > c0


def test_uncompiled_kernels_plan_a_fixed_orientation_query():
    """Uncompiled, numba's missing bounds checks cannot hide an index error (the final path check
    wrapped a fixed angle with q's periodic indices on a narrower array: compiled, it wrote out of
    bounds; uncompiled, IndexError)."""
    code = ("import sfplanner as sf\n"
            "from sfplanner import _jit, paper\n"
            "from sfplanner.mechanism.threerrr import configuration_from_pose\n"
            "assert _jit.MODE == 'python'\n"
            "m = paper.QUERIES['3rrr-fixed-orientation'].load_mechanism()\n"
            "qs = configuration_from_pose(0.4, -0.6, 0.0, '+++', m)\n"
            "qg = configuration_from_pose(0.5, -0.5, 0.0, '+++', m)\n"
            "r = sf.plan(m, qs, qg, b_max=3.333, r=0.3, fixed={'theta': 0.0})\n"
            "print(r.status)\n")
    env = dict(os.environ, SFPLANNER_JIT="python", PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "found", r.stderr[-2000:]


@pytest.mark.skipif(_jit.MODE != "compile", reason="the suite forces SFPLANNER_JIT=compile; this checks numba's cache")
def test_a_kernel_cached_for_other_sources_is_compiled_again(tmp_path, monkeypatch):
    """numba checks a cached kernel against its own file only; a kernel cached under another
    cache_key (another state of the package's sources: a callee edited elsewhere) is emptied
    from the cache, and the stamp names the new key."""
    import importlib.util

    src = tmp_path / "kmod.py"
    src.write_text("def twice(x):\n    return 2 * x\n")
    spec = importlib.util.spec_from_file_location("kmod_stale_cache", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(_jit, "cache_key", lambda: "key-one")
    k1 = _jit.njit(mod.twice)
    assert k1(3) == 6
    index = k1._cache._cache_file
    assert index._load_index(), "compiled and saved"
    stamp = Path(k1._cache.cache_path) / "kmod_stale_cache.twice.sfplanner-key"
    assert stamp.read_text() == "key-one"
    _jit.njit(mod.twice)  # same key: the cache is kept
    assert index._load_index()
    monkeypatch.setattr(_jit, "cache_key", lambda: "key-two")
    k2 = _jit.njit(mod.twice)
    assert not k2._cache._cache_file._load_index(), "emptied: numba compiles it again"
    assert stamp.read_text() == "key-two"
    assert k2(4) == 8
