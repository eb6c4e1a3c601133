"""Exhaustive atlases at decreasing r: charts, seconds, us/chart and peak memory per chart.

Timing and memory are separate builds (tracemalloc slows Python down); memory is the
peak of Python allocations traced by tracemalloc during the build, divided by the charts.
"""
from __future__ import annotations

import gc
import time
import tracemalloc

import sfplanner as sf

from .problems import get

#: (query whose start and parameters are used, r values).  Chart counts go roughly as 1/r^2
#: (in the default x = [q, b / b_max]): the sinusoid's component has ~950 charts at r = 0.2
#: and ~8.9e3 at r = 0.063, the 3-RRR's (+,+,+) component at fixed orientation ~1.0e3 at
#: r = 0.5 and ~9.0e3 at r = 0.16; the smallest r of FULL gives about 10^5.
FULL = {"sinusoid": [0.2, 0.063, 0.019], "rrr_fixed": [0.5, 0.16, 0.045]}
QUICK = {"sinusoid": [0.4, 0.2], "rrr_fixed": [0.8, 0.5]}
SMOKE = {"sinusoid": [0.8]}


def build(q, r: float, max_charts: int, time_limit: float | None):
    kw = q.plan_kwargs()
    kw["r"] = r
    return sf.build_atlas(q.make_mechanism(), q.q_start, max_charts=max_charts, time_limit=time_limit, **kw)


def run(plan: dict, max_charts: int = 150_000, time_limit: float | None = 900.0, memory: bool = True) -> list[dict]:
    rows = []
    for name, rs in plan.items():
        q = get([name])[0]
        for r in rs:
            gc.collect()
            t0 = time.perf_counter()
            atlas = build(q, r, max_charts, time_limit)
            sec = time.perf_counter() - t0
            n = len(atlas)
            row = {"query": name, "r": r, "charts": n, "status": atlas.status, "seconds": sec,
                   "us_per_chart": 1e6 * sec / max(n, 1)}
            del atlas
            if memory:
                gc.collect()
                tracemalloc.start()
                atlas = build(q, r, max_charts, None if time_limit is None else 3 * time_limit)
                _, peak = tracemalloc.get_traced_memory()
                tracemalloc.stop()
                row["peak_bytes"] = int(peak)
                row["bytes_per_chart"] = peak / max(len(atlas), 1)
                row["memory_charts"] = len(atlas)
                del atlas
            rows.append(row)
            print(f"  scaling {name} r={r:g}: {n} charts, {sec:.2f} s, {row['us_per_chart']:.0f} us/chart"
                  + (f", {row['bytes_per_chart'] / 1024:.1f} KiB/chart" if memory else ""), flush=True)
    return rows


def ratios(rows: list[dict]) -> dict:
    """us/chart of the largest atlas over the smallest one, per query."""
    out = {}
    for name in sorted({r["query"] for r in rows}):
        rr = sorted((r for r in rows if r["query"] == name and r["status"] == "complete"), key=lambda r: r["charts"])
        if len(rr) >= 2:
            out[name] = {"from_charts": rr[0]["charts"], "to_charts": rr[-1]["charts"],
                         "us_per_chart_ratio": rr[-1]["us_per_chart"] / rr[0]["us_per_chart"]}
            if "bytes_per_chart" in rr[0]:
                out[name]["bytes_per_chart_ratio"] = rr[-1]["bytes_per_chart"] / rr[0]["bytes_per_chart"]
    return out
