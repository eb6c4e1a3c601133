"""The paper's examples as runnable demos (``sfplanner demo NAME``)."""
from __future__ import annotations

from typing import Callable

from . import paper

DEMOS: dict[str, dict] = {
    "sinusoid": {"title": "Sec. IV-A: the sinusoidal C-space, v = [q1, q2] (Fig. 8 right)", "frame": None},
}


def run(name: str, progress: Callable[[dict], None] | None = None):
    """Plan the named demo; returns (mechanism, PlanResult)."""
    from .planner import plan

    if name == "sinusoid":
        mech = paper.sinusoid()
        q = dict(paper.SINUSOID_QUERY)
        res = plan(mech, q.pop("q_start"), q.pop("q_goal"), progress=progress, **q)
        return mech, res
    raise KeyError(name)
