"""The paper's examples as runnable demos (``sfplanner demo NAME``).

The 3-RRR demos load ``urdf/3rrr.yaml``: the repository's (beside the package: a clone or an
editable install), else the copy a wheel installs under ``<prefix>/share/sfplanner/urdf``.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Callable

from . import paper
from .errors import SfPlannerError

#: Where the shipped mechanisms are looked for, in order.
URDF_DIRS = (Path(__file__).resolve().parents[1] / "urdf", Path(sys.prefix) / "share" / "sfplanner" / "urdf")
URDF_DIR = URDF_DIRS[0]


def shipped(filename: str) -> Path:
    """A shipped mechanism file (e.g. ``"3rrr.yaml"``): the first of :data:`URDF_DIRS` that has it."""
    for folder in URDF_DIRS:
        if (folder / filename).is_file():
            return folder / filename
    raise SfPlannerError(f"{filename} is not in the repository's urdf/ folder nor installed in "
                         f"{URDF_DIRS[1]}; run from a clone, or install sfplanner from its wheel or sources")

DEMOS: dict[str, dict] = {
    "sinusoid": {
        "title": "Sec. IV-A: the sinusoidal C-space, v = [q1, q2] (Fig. 8 right)", "frame": None,
    },
    "3rrr-fixed-orientation": {
        "title": "Sec. IV-B, Fig. 11: 3-RRR, theta = 0, p_s = (0.4, -0.6) -> p_g = (1.4, 1.5), mode (+,+,+)",
        "frame": "platform",
        "start": (0.4, -0.6, 0.0, "+++"), "goal": (1.4, 1.5, 0.0, "+++"),
        "options": {"b_max": 3.333, "r": 0.2, "epsilon": 0.25, "fixed": {"theta": 0.0}},
    },
    "3rrr-mode-change": {
        "title": "Sec. IV-B, Fig. 12: 3-RRR, (-0.3, -0.9, 0) mode (+,-,-) -> (0.5, 1.9, -pi/2) mode (-,+,-)",
        "frame": "platform",
        "start": (-0.3, -0.9, 0.0, "+--"), "goal": (0.5, 1.9, -math.pi / 2, "-+-"),
        "options": {"b_max": 3.333, "r": 0.3, "epsilon": 0.25},
    },
}


def mechanism(name: str):
    """The demo's mechanism."""
    if name == "sinusoid":
        return paper.sinusoid()
    from .mechanism.pinocchio_model import load_mechanism

    return load_mechanism(shipped("3rrr.yaml"))


def run(name: str, progress: Callable[[dict], None] | None = None):
    """Plan the named demo; returns (mechanism, PlanResult)."""
    from .planner import plan

    if name not in DEMOS:
        raise SfPlannerError(f"unknown demo {name!r}; choose one of {list(DEMOS)}")
    mech = mechanism(name)
    if name == "sinusoid":
        q = dict(paper.SINUSOID_QUERY)
        return mech, plan(mech, q.pop("q_start"), q.pop("q_goal"), progress=progress, **q)
    from .mechanism.threerrr import configuration_from_pose

    d = DEMOS[name]
    q_s = configuration_from_pose(*d["start"][:3], d["start"][3], mech)
    q_g = configuration_from_pose(*d["goal"][:3], d["goal"][3], mech)
    return mech, plan(mech, q_s, q_g, progress=progress, **d["options"])
