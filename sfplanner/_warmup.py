"""Compile every engine kernel into numba's on-disk cache, then write the marker that tells later
processes to run compiled (see :mod:`sfplanner._jit`).

    python -m sfplanner._warmup [MARKER]      (started in the background by the first run)

It plans the paper's queries (the sinusoid: a path, a coarse exhaustive atlas and a query on it;
the two 3-RRR demos), which call every kernel with the argument types the planner uses.  Run with ``SFPLANNER_JIT=compile``.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path


def _steps():
    """The small queries, each a callable."""
    import numpy as np

    import sfplanner as sf
    from sfplanner import paper

    q = paper.SINUSOID_QUERY
    mech = paper.sinusoid()

    def sinusoid_path():
        sf.plan(mech, q["q_start"], q["q_goal"], b_max=q["b_max"], r=0.5)

    def sinusoid_atlas():
        atlas = sf.build_atlas(mech, q["q_start"], b_max=q["b_max"], r=0.8)
        inside = np.asarray(atlas.centers)[np.asarray(atlas.in_domain, dtype=bool)]
        atlas.plan(q["q_start"], inside[-1][:3])

    def rrr():
        from sfplanner import demos

        demos.run("3rrr-fixed-orientation")
        demos.run("3rrr-mode-change")

    return [sinusoid_path, sinusoid_atlas, rrr]


def warm_up() -> tuple[float, list[str]]:
    """Plan the small queries (compiling what is not cached); returns the seconds it took and the
    steps that failed (e.g. no shipped 3-RRR, or no Pinocchio: their kernels compile on first use)."""
    t0 = time.perf_counter()
    failed = []
    for step in _steps():
        try:
            step()
        except Exception as exc:  # noqa: BLE001 - a warm-up step is best effort
            failed.append(f"{step.__name__}: {type(exc).__name__}: {exc}")
    return time.perf_counter() - t0, failed


def main(argv: list[str] | None = None) -> int:
    from sfplanner import _jit

    argv = sys.argv[1:] if argv is None else argv
    mark = Path(argv[0]) if argv else _jit.marker()
    if _jit.MODE != "compile":
        print("sfplanner._warmup: run with SFPLANNER_JIT=compile", file=sys.stderr)
        return 64
    lock = mark.with_suffix(".lock")
    try:
        seconds, failed = warm_up()
        mark.parent.mkdir(parents=True, exist_ok=True)
        mark.write_text(f"kernels compiled in {_jit.compile_seconds():.1f} s (warm-up {seconds:.1f} s)\n"
                        + "".join(f"failed: {f}\n" for f in failed))
    finally:
        lock.unlink(missing_ok=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
