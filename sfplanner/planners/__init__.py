"""Planners beside the paper's A* (which lives in :mod:`sfplanner.search` and :mod:`sfplanner.planner`).

* :mod:`sfplanner.planners.rrt`: a bidirectional randomized atlas planner (AtlasRRT-like).
* :mod:`sfplanner.planners.anytime`: weighted A* with decreasing weights, each answer with its bound.
"""
from __future__ import annotations

#: The planner names :func:`sfplanner.plan` accepts (the first is the default).
PLANNERS = ("astar", "rrt", "anytime")
