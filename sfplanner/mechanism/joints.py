"""Joint kinds of a Pinocchio model and how each maps to coordinates of ``q``.

``q`` holds one coordinate per joint, in Pinocchio's velocity order.  A revolute or prismatic
joint is its Pinocchio coordinate; a continuous joint (Pinocchio's ``(cos, sin)`` pair) is one
angle.  :class:`JointLayout` holds the names, kinds, bounds and periodic coordinates, and maps
``q`` to Pinocchio's configuration and back.  A new joint kind is added here: its name in
:data:`KINDS`, its Pinocchio joint models, its coordinates and its default bounds.
"""
from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import MechanismError
from .spec import closest, error

TWO_PI = 2.0 * math.pi
#: A revolute joint whose limits span at least this much is a periodic coordinate.
PERIODIC_SPAN = TWO_PI - 1e-4
#: Limits beyond this magnitude are treated as infinite (URDF parsers use huge numbers).
INFINITE_LIMIT = 1e10

#: Pinocchio joint models (``JointModel.shortname()``) of each supported kind.
KINDS: dict[str, frozenset[str]] = {
    "revolute": frozenset({"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}),
    "continuous": frozenset({"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
                             "JointModelRevoluteUnboundedUnaligned"}),
    "prismatic": frozenset({"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}),
}
_UNSUPPORTED_HINT = {
    "JointModelFreeFlyer": "floating joints are out of scope: fix the root to the world (remove the floating "
                           "joint) and describe a moving base with prismatic/revolute joints",
    "JointModelPlanar": "planar joints are out of scope: replace it by prismatic x, prismatic y and a revolute",
    "JointModelSpherical": "model a spherical joint as three revolute joints with concurrent axes",
    "JointModelSphericalZYX": "model a spherical joint as three revolute joints with concurrent axes",
    "JointModelTranslation": "model it as three prismatic joints",
    "JointModelComposite": "several joints in one MJCF body become one composite joint in Pinocchio 4.1.0 (named "
                           "Composite_<first joint>), which sfplanner does not support yet: give each joint its "
                           "own body (nest a body without geometry, at pos 0, for each further joint)",
}


def resolve_bounds(bounds: Mapping[str, tuple[float, float]], names: Sequence[str],
                   source: str | Path) -> dict[int, tuple[float, float]]:
    """YAML ``bounds`` -> {coordinate index: (lower, upper)}.

    A key is a joint name or a shell-style pattern (``*``, ``?``, ``[...]``, matched with
    :func:`fnmatch.fnmatchcase`); a name beats a pattern, and an earlier pattern beats a later
    one.  A name or pattern that matches no joint is an error naming it.
    """
    out: dict[int, tuple[float, float]] = {}
    patterns = [(k, v) for k, v in bounds.items() if any(ch in k for ch in "*?[")]
    for key, val in bounds.items():
        if key in dict(patterns):
            continue
        if key not in names:
            raise error(source, f"bounds.{key}", f"unknown joint {key!r}; {closest(key, names)}",
                        "use a joint name of the model (see Mechanism.names), or a pattern such as 'slider*'")
        out[names.index(key)] = (float(val[0]), float(val[1]))
    for key, val in patterns:
        hits = [i for i, n in enumerate(names) if fnmatch.fnmatchcase(n, key)]
        if not hits:
            raise error(source, f"bounds.{key}", f"pattern {key!r} matches no joint; known: {list(names)[:12]}",
                        "fix the pattern or remove it")
        for i in hits:
            out.setdefault(i, (float(val[0]), float(val[1])))
    return out


def joint_kind(model: Any, j: int, source: str | Path, fieldname: str) -> str:
    """The kind (a key of :data:`KINDS`) of joint ``j`` of ``model``, or a :class:`MechanismError`."""
    short = model.joints[j].shortname()
    for kind, shorts in KINDS.items():
        if short in shorts:
            return kind
    hint = _UNSUPPORTED_HINT.get(short, "use revolute, continuous or prismatic joints only")
    raise error(source, fieldname, f"joint {model.names[j]!r} has unsupported type {short}", hint)


def check_joint_types(model: Any, source: str | Path, fieldname: str) -> None:
    """Raise a :class:`MechanismError` for the first joint of an unsupported kind."""
    for j in range(1, model.njoints):
        joint_kind(model, j, source, fieldname)


@dataclass
class JointLayout:
    """Coordinates of ``q`` for a Pinocchio model: names, kinds, bounds, periodic indices.

    ``lower``/``upper`` (nq,) are the domain D (radians or metres, +-inf where unbounded);
    ``periodic`` the indices of period-2 pi coordinates.
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    periodic: np.ndarray
    pin_nq: int
    _plain_v: np.ndarray
    _plain_q: np.ndarray
    _cont_v: np.ndarray
    _cos_q: np.ndarray
    _sin_q: np.ndarray

    @property
    def nq(self) -> int:
        return len(self.names)

    @classmethod
    def from_model(cls, model: Any, source: str | Path,
                   bounds: Mapping[str, tuple[float, float]] | None = None, *,
                   validate: bool = True) -> "JointLayout":
        """Read the joints of ``model`` (velocity order), their limits, and the ``bounds`` overrides.

        ``validate=False`` skips the checks of the ranges (for the coordinate map alone)."""
        src = str(source)
        joints = sorted(range(1, model.njoints), key=lambda j: model.joints[j].idx_v)
        names, kinds, lo, hi = [], [], [], []
        for j in joints:
            jm = model.joints[j]
            jname = model.names[j]
            kind = joint_kind(model, j, src, "joints")
            names.append(jname)
            kinds.append(kind)
            if kind == "continuous":
                lo.append(-math.inf)
                hi.append(math.inf)
            else:
                a = float(model.lowerPositionLimit[jm.idx_q])
                b = float(model.upperPositionLimit[jm.idx_q])
                lo.append(-math.inf if a <= -INFINITE_LIMIT else a)
                hi.append(math.inf if b >= INFINITE_LIMIT else b)
        if not names:
            raise MechanismError(f"{src}: the model has no movable joints. Fix: give a model with "
                                 "revolute, continuous or prismatic joints")
        names_t = tuple(names)
        given = resolve_bounds(bounds or {}, names_t, src)
        unset = [k for k in range(len(names)) if k not in given and lo[k] == hi[k]]
        bad_prismatic = [names[k] for k in unset if kinds[k] == "prismatic"]
        if bad_prismatic and validate:
            raise error(src, "bounds", f"prismatic joint(s) {bad_prismatic} have no usable limit (the model's "
                        f"range is [{lo[unset[0]]}, {hi[unset[0]]}], e.g. a URDF <limit> without lower/upper)",
                        "give each a range in metres under 'bounds' (e.g. bounds: {" + f"{bad_prismatic[0]}"
                        ": [-0.1, 0.1]}), or one range for several with a wildcard (bounds: {'*': [-0.1, 0.1]})")
        for k in unset:  # a revolute joint with no usable limit is a full turn: periodic, like continuous
            lo[k], hi[k] = -math.inf, math.inf
        for k, (a, b) in given.items():
            lo[k], hi[k] = a, b
        lower = np.array(lo, dtype=float)
        upper = np.array(hi, dtype=float)
        nq = len(names)
        span = upper - lower
        periodic = [k for k in range(nq)
                    if kinds[k] != "prismatic" and (not np.isfinite(span[k]) or span[k] >= PERIODIC_SPAN)]
        bad = [names[k] for k in range(nq) if not lower[k] < upper[k]]
        if bad and validate:
            ranges = {names[k]: [float(lower[k]), float(upper[k])] for k in range(nq) if names[k] in bad}
            raise error(src, f"bounds.{bad[0]}", f"joint(s) {bad} have an empty range {ranges}",
                        "widen their limits in the model file or override them under 'bounds'")
        if model.nv != nq:
            raise MechanismError(f"{src}: Pinocchio model has nv = {model.nv} but {nq} joints were read")
        idx_q = np.array([model.joints[j].idx_q for j in joints])
        is_cont = np.array([k == "continuous" for k in kinds])
        return cls(names=names_t, kinds=tuple(kinds), lower=lower, upper=upper,
                   periodic=np.array(periodic, dtype=int), pin_nq=int(model.nq),
                   _plain_v=np.nonzero(~is_cont)[0], _plain_q=idx_q[~is_cont], _cont_v=np.nonzero(is_cont)[0],
                   _cos_q=idx_q[is_cont], _sin_q=idx_q[is_cont] + 1)

    def to_pinocchio(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (pin_nq,) of q (nq,): continuous joints as (cos, sin)."""
        qp = np.empty(self.pin_nq)
        qp[self._plain_q] = q[self._plain_v]
        c = q[self._cont_v]
        qp[self._cos_q] = np.cos(c)
        qp[self._sin_q] = np.sin(c)
        return qp

    def from_pinocchio(self, qp: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_pinocchio` (continuous angles in (-pi, pi])."""
        q = np.empty(self.nq)
        q[self._plain_v] = qp[self._plain_q]
        q[self._cont_v] = np.arctan2(qp[self._sin_q], qp[self._cos_q])
        return q


def joint_frame(model: Any, jid: int) -> int:
    """Id of the frame of joint ``jid`` (the universe frame for 0): the parent frame of its frames."""
    if jid == 0:
        return 0
    for i, f in enumerate(model.frames):
        if f.parentJoint == jid and str(f.type).endswith("JOINT") and f.name == model.names[jid]:
            return i
    return 0


def body_name(model: Any, jid: int) -> str:
    """Name of the body frame carried by joint ``jid`` (the joint's name if there is none)."""
    for f in model.frames:
        if f.parentJoint == jid and str(f.type).endswith("BODY"):
            return f.name
    return model.names[jid]
