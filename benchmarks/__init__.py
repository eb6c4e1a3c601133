"""Benchmarks of sfplanner against OMPL's constrained planners (issue 5).

Run ``python -m benchmarks.run`` (add ``--quick`` for a fast smoke run); see docs/benchmarks.md.
"""
