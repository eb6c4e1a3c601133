"""Keeps benchmarks/collisions.py from rotting: one round of its clearance timing (no timing asserts)."""
from __future__ import annotations

from benchmarks import collisions


def test_clearance_benchmark_rows():
    rows = collisions.run(repeats=1)
    # the shipped post (3 link-link + 4 link-post pairs), then 4 and 16 more spheres of 4 pairs each
    assert [r["obstacles"] for r in rows] == [1, 5, 17] and [r["pairs"] for r in rows] == [7, 23, 71]
    assert all(r["us_clearance"] > 0 and r["us_evaluate1"] > 0 for r in rows)
