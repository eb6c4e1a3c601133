"""Benchmarks of sfplanner against OMPL's constrained planners (issue 5).

Run ``python -m benchmarks.run`` (add ``--quick`` for a fast smoke run); see docs/benchmarks.md.
"""

import os

# Benchmarks time compiled kernels (their warm-up compiles or loads the cache); never 'auto'.
os.environ.setdefault("SFPLANNER_JIT", "compile")
