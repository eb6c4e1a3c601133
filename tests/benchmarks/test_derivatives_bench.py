"""Keeps benchmarks.derivatives from rotting: one round on the sinusoid, every variant, and its report section."""
from __future__ import annotations

from benchmarks import derivatives, report


def test_every_way_of_giving_the_sinusoid_is_measured_and_reported():
    rows = derivatives.measure("sinusoid", 1)
    assert [r["variant"] for r in rows] == list(derivatives.VARIANTS)
    assert all(r["status"] == "found" and r["check_ok"] for r in rows)
    assert rows[0]["derivatives"]["jacobian"].startswith("complex step")
    for r in rows:
        r["per_chart_vs_hand_fused"] = r["us_per_chart"] / rows[-1]["us_per_chart"]
        r["target"] = derivatives.TARGETS.get(r["variant"])
    md = "\n".join(report.derivatives_section({"machine": {"date_utc": "now"}, "repeats": 1, "ompl_note": "not run",
                                               "queries": {"sinusoid": {"rows": rows}}}))
    assert md.count("| sinusoid |") == len(rows) and "OMPL: not run" in md
