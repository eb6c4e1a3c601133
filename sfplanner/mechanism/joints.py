"""Joint kinds of a Pinocchio model and how each maps to coordinates of ``q``.

``q`` holds plain coordinates, in Pinocchio's velocity order.  A revolute or prismatic joint is
its Pinocchio coordinate; a continuous joint (Pinocchio's ``(cos, sin)`` pair) is one angle; a
ball (spherical) joint is its unit quaternion ``(qx, qy, qz, qw)``, four coordinates named
``<joint>.qx`` ... ``<joint>.qw``, with the extra equation ``(|quat|^2 - 1) / 16 = 0`` (its row
``<joint>.unit``) and Pinocchio's kinematics evaluated at ``quat / |quat|`` (docs/method.md,
"Ball joints").  Multi-DoF joints are first split into these (:func:`split_joints`):
free-flyer -> prismatic x, y, z + ball; planar -> prismatic x, y + continuous theta; universal
-> two revolutes; translation -> three prismatics; ZYX spherical -> ball; an MJCF composite (a
body with several joints) -> its joints in a chain.  :class:`JointLayout` holds the names,
kinds, bounds and periodic coordinates, maps ``q`` to Pinocchio's configuration and back, and
lifts Pinocchio's tangent-space derivatives to derivatives in ``q`` (:meth:`JointLayout.lift`).
A new joint kind is added here: its Pinocchio joint models in :data:`KINDS` (or a split rule
in :func:`split_joints`), its coordinates and its default bounds.
"""
from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..coords import TWO_PI
from ..errors import MechanismError
from .spec import JointOverride, closest, error

#: A revolute joint whose limits span at least this much is a periodic coordinate.
PERIODIC_SPAN = TWO_PI - 1e-4
#: Limits beyond this magnitude are treated as infinite (URDF parsers use huge numbers).
INFINITE_LIMIT = 1e10
#: Default bounds of a quaternion coordinate: +-this (Pinocchio's own; |component| <= 1 on the sphere).
QUATERNION_BOUND = 1.01
#: Quaternion coordinate suffixes, in Pinocchio's order (x, y, z, w).
QUATERNION_NAMES = ("qx", "qy", "qz", "qw")
#: Suffix of a ball joint's norm row in ``Mechanism.rows``.
NORM_ROW = "unit"
#: A ball's norm row is ``NORM_SCALE (|quat|^2 - 1)``.  With 1/16 its gradient on the unit sphere is
#: ``quat^T / 8``, which cancels the factor 8 of ``dv/dquat = 2 G`` in ``det(Phi_y)``: det(Phi_y) in
#: quaternion coordinates is then +-det(Phi_y) in Pinocchio's angular-velocity coordinates, so
#: b = 1/det and ``b_max`` keep the units they have with revolute joints (docs/method.md, "Ball joints").
NORM_SCALE = 1.0 / 16.0

#: Pinocchio joint models (``JointModel.shortname()``) of each supported kind (after :func:`split_joints`).
KINDS: dict[str, frozenset[str]] = {
    "revolute": frozenset({"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}),
    "continuous": frozenset({"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
                             "JointModelRevoluteUnboundedUnaligned"}),
    "prismatic": frozenset({"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}),
    "ball": frozenset({"JointModelSpherical"}),
}
_UNSUPPORTED_HINT = {
    "JointModelMimic": "mimic joints are not supported: write the coupling as a loop, or remove the mimic",
    "JointModelHelicalUnaligned": "helical joints are not supported: use a revolute and a prismatic joint "
                                  "coupled by a loop",
    "JointModelEllipsoid": "ellipsoid joints are not supported: use a ball joint",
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


def quaternion_g(u: np.ndarray) -> np.ndarray:
    """G(u), (3, 4): ``G(u) p = Im(conj(u) * p)`` for quaternions (x, y, z, w); for a unit ``u``
    its rows are orthonormal and orthogonal to ``u``, and ``2 G(u) du`` is the angular velocity
    (local frame) of ``du`` tangent at ``u``."""
    x, y, z, w = u
    return np.array([[w, z, -y, -x], [-z, w, x, -y], [y, -x, w, -z]])


@dataclass(frozen=True)
class Ball:
    """A ball joint's coordinates: ``coords`` (4 indices of q), ``pin_q`` (4 of Pinocchio's q),
    ``pin_v`` (3 of Pinocchio's tangent)."""

    name: str
    coords: np.ndarray
    pin_q: np.ndarray
    pin_v: np.ndarray


@dataclass
class JointLayout:
    """Coordinates of ``q`` for a Pinocchio model: names, kinds, bounds, periodic indices.

    ``lower``/``upper`` (nq,) are the domain D (radians or metres, +-inf where unbounded;
    +-QUATERNION_BOUND for quaternion coordinates); ``periodic`` the indices of period-2 pi
    coordinates; ``kinds`` one per coordinate ("ball" for each of a ball's four); ``joints``
    (name, kind) per joint; ``balls`` the ball joints (their norm rows follow the loop rows).
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    periodic: np.ndarray
    pin_nq: int
    pin_nv: int
    _plain_v: np.ndarray
    _plain_q: np.ndarray
    _cont_v: np.ndarray
    _cos_q: np.ndarray
    _sin_q: np.ndarray
    #: Pinocchio tangent index of each 1-DoF coordinate (the others: -1).
    _tangent: np.ndarray
    joints: tuple[tuple[str, str], ...] = ()
    balls: tuple[Ball, ...] = field(default_factory=tuple)

    @property
    def nq(self) -> int:
        return len(self.names)

    @property
    def norm_rows(self) -> tuple[str, ...]:
        """Names of the balls' norm rows (appended to the loop rows)."""
        return tuple(f"{b.name}.{NORM_ROW}" for b in self.balls)

    @classmethod
    def from_model(cls, model: Any, source: str | Path,
                   bounds: Mapping[str, tuple[float, float]] | None = None, *,
                   validate: bool = True) -> "JointLayout":
        """Read the joints of ``model`` (velocity order), their limits, and the ``bounds`` overrides.

        ``validate=False`` skips the checks of the ranges (for the coordinate map alone)."""
        src = str(source)
        jids = sorted(range(1, model.njoints), key=lambda j: model.joints[j].idx_v)
        names: list[str] = []
        kinds: list[str] = []
        lo: list[float] = []
        hi: list[float] = []
        joints: list[tuple[str, str]] = []
        balls: list[Ball] = []
        tangent: list[int] = []
        plain_v, plain_q, cont_v, cos_q = [], [], [], []
        for j in jids:
            jm = model.joints[j]
            jname = model.names[j]
            kind = joint_kind(model, j, src, "joints")
            joints.append((jname, kind))
            k = len(names)
            if kind == "ball":
                names += [f"{jname}.{c}" for c in QUATERNION_NAMES]
                kinds += ["ball"] * 4
                lo += [-QUATERNION_BOUND] * 4
                hi += [QUATERNION_BOUND] * 4
                tangent += [-1] * 4
                balls.append(Ball(jname, np.arange(k, k + 4), np.arange(jm.idx_q, jm.idx_q + 4),
                                  np.arange(jm.idx_v, jm.idx_v + 3)))
                continue
            names.append(jname)
            kinds.append(kind)
            tangent.append(jm.idx_v)
            if kind == "continuous":
                lo.append(-math.inf)
                hi.append(math.inf)
                cont_v.append(k)
                cos_q.append(jm.idx_q)
            else:
                a = float(model.lowerPositionLimit[jm.idx_q])
                b = float(model.upperPositionLimit[jm.idx_q])
                lo.append(-math.inf if a <= -INFINITE_LIMIT else a)
                hi.append(math.inf if b >= INFINITE_LIMIT else b)
                plain_v.append(k)
                plain_q.append(jm.idx_q)
        if not names:
            raise MechanismError(f"{src}: the model has no movable joints. Fix: give a model with "
                                 "revolute, continuous, prismatic or ball joints")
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
        # the translations split from a free / planar / translation joint (split_joints) have no limits
        inf_prismatic = [names[k] for k in range(len(names)) if kinds[k] == "prismatic" and k not in given
                         and names[k][-2:] in (".x", ".y", ".z")
                         and not (math.isfinite(lo[k]) and math.isfinite(hi[k]))]
        if inf_prismatic and validate:
            stem = inf_prismatic[0][:-2]
            raise error(src, "bounds", f"the translation coordinate(s) {inf_prismatic} of a free, planar or "
                        "translation joint are unbounded", "give each a finite range in metres under 'bounds' "
                        f"(a pattern covers several: bounds: {{'{stem}.[xyz]': [-0.5, 0.5]}}), or fix the joint "
                        f"at its placement in the model (joints: {{{stem}: fixed}})")
        lower = np.array(lo, dtype=float)
        upper = np.array(hi, dtype=float)
        nq = len(names)
        span = upper - lower
        periodic = [k for k in range(nq) if kinds[k] not in ("prismatic", "ball")
                    and (not np.isfinite(span[k]) or span[k] >= PERIODIC_SPAN)]
        bad = [names[k] for k in range(nq) if not lower[k] < upper[k]]
        if bad and validate:
            ranges = {names[k]: [float(lower[k]), float(upper[k])] for k in range(nq) if names[k] in bad}
            raise error(src, f"bounds.{bad[0]}", f"joint(s) {bad} have an empty range {ranges}",
                        "widen their limits in the model file or override them under 'bounds'")
        if model.nv != nq - len(balls):
            raise MechanismError(f"{src}: Pinocchio model has nv = {model.nv} but {nq} coordinates were read")
        ia = lambda v: np.array(v, dtype=int)  # noqa: E731
        return cls(names=names_t, kinds=tuple(kinds), lower=lower, upper=upper,
                   periodic=np.array(periodic, dtype=int), pin_nq=int(model.nq), pin_nv=int(model.nv),
                   _plain_v=ia(plain_v), _plain_q=ia(plain_q), _cont_v=ia(cont_v), _cos_q=ia(cos_q),
                   _sin_q=ia(cos_q) + 1, _tangent=ia(tangent), joints=tuple(joints), balls=tuple(balls))

    def neutral(self, q: np.ndarray) -> np.ndarray:
        """``q`` with every ball at the identity quaternion (a default guess)."""
        q = np.array(q, dtype=float)
        for b in self.balls:
            q[b.coords] = (0.0, 0.0, 0.0, 1.0)
        return q

    def to_pinocchio(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (pin_nq,) of q (nq,): continuous joints as (cos, sin), quaternions
        normalised (a zero quaternion gives NaN)."""
        qp = np.empty(self.pin_nq)
        qp[self._plain_q] = q[self._plain_v]
        c = q[self._cont_v]
        qp[self._cos_q] = np.cos(c)
        qp[self._sin_q] = np.sin(c)
        for b in self.balls:
            u = q[b.coords]
            n = math.sqrt(float(u @ u))
            qp[b.pin_q] = u / n if n > 0.0 else np.nan
        return qp

    def from_pinocchio(self, qp: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_pinocchio` (continuous angles in (-pi, pi])."""
        q = np.empty(self.nq)
        q[self._plain_v] = qp[self._plain_q]
        q[self._cont_v] = np.arctan2(qp[self._sin_q], qp[self._cos_q])
        for b in self.balls:
            q[b.coords] = qp[b.pin_q]
        return q

    def tangent_map(self, q: np.ndarray) -> np.ndarray:
        """V (pin_nv, nq): Pinocchio's tangent velocity of a change dq is ``V dq`` (identity on
        1-DoF coordinates; ``2 G(u) / |quat|`` for a ball, u = quat / |quat|)."""
        V = np.zeros((self.pin_nv, self.nq))
        one = np.nonzero(self._tangent >= 0)[0]
        V[self._tangent[one], one] = 1.0
        for b in self.balls:
            p = q[b.coords]
            n = math.sqrt(float(p @ p))
            c0, v0 = int(b.coords[0]), int(b.pin_v[0])
            V[v0:v0 + 3, c0:c0 + 4] = 2.0 * quaternion_g(p / n) / n
        return V

    def lift(self, q: np.ndarray, out: tuple[np.ndarray, ...], order: int) -> tuple[np.ndarray, ...]:
        """Pinocchio-tangent derivatives ``(phi, Jv, Hv)`` of the loop rows -> derivatives in q,
        with the balls' norm rows ``NORM_SCALE (|quat|^2 - 1)`` appended.

        ``Jv`` (nl, nv) and ``Hv[i, j, k] = D_k D_j phi_i`` (nl, nv, nv; iterated derivatives
        along Pinocchio's local perturbations, not symmetric within a ball) become
        ``J = Jv V`` and ``H = V^T sym(Hv) V + sum_m Jv[:, m] W_m`` with V from
        :meth:`tangent_map` and ``W_m`` the second derivative of the ball's local exponential
        coordinate m, ``-2 (G[m, j] p_i + G[m, i] p_j) / |p|^3`` (p the quaternion, G = G(p/|p|)).
        Exact everywhere (docs/method.md, "Ball joints").  Without balls ``out`` is returned as is.
        """
        if not self.balls:
            return out
        phi = out[0]
        nb = len(self.balls)
        quats = [q[b.coords] for b in self.balls]
        norms = np.array([NORM_SCALE * (float(p @ p) - 1.0) for p in quats])
        phi_full = np.concatenate([phi, norms])
        if order == 0:
            return (phi_full,)
        Jv = out[1]
        nl, nq = phi.size, self.nq
        one = np.nonzero(self._tangent >= 0)[0]
        tan = self._tangent[one]
        blocks = []  # (first coordinate, first tangent index, 3x4 block of V) per ball
        for b, p in zip(self.balls, quats):
            n = math.sqrt(float(p @ p))
            blocks.append((int(b.coords[0]), int(b.pin_v[0]), 2.0 * quaternion_g(p / n) / n))

        def times_v(X: np.ndarray) -> np.ndarray:
            """X @ V for X (..., nv), V = tangent_map(q): a gather on the 1-DoF columns, 3x4 blocks."""
            Y = np.empty(X.shape[:-1] + (nq,))
            Y[..., one] = X[..., tan]
            lead = X.shape[:-1]
            for c0, v0, B in blocks:
                Y[..., c0:c0 + 4] = (X[..., v0:v0 + 3].reshape(-1, 3) @ B).reshape(lead + (4,))
            return Y

        J = np.zeros((nl + nb, nq))
        J[:nl] = times_v(Jv)
        for i, (b, p) in enumerate(zip(self.balls, quats)):
            J[nl + i, b.coords[0]:b.coords[0] + 4] = 2.0 * NORM_SCALE * p
        if order == 1:
            return phi_full, J
        Hv = out[2]
        Hs = 0.5 * (Hv + Hv.transpose(0, 2, 1))
        # V^T Hs_i V for every row i (Hs_i symmetric: (Hs_i V)^T V = V^T Hs_i V)
        H = np.zeros((nl + nb, nq, nq))
        H[:nl] = times_v(times_v(Hs).transpose(0, 2, 1))
        for i, ((c0, v0, _), p) in enumerate(zip(blocks, quats)):
            n = math.sqrt(float(p @ p))
            G = quaternion_g(p / n)
            W = -2.0 * (G[:, None, :] * p[None, :, None] + G[:, :, None] * p[None, None, :]) / n ** 3  # (3, 4, 4)
            H[:nl, c0:c0 + 4, c0:c0 + 4] += (Jv[:, v0:v0 + 3] @ W.reshape(3, 16)).reshape(nl, 4, 4)
            H[nl + i, c0:c0 + 4, c0:c0 + 4] = 2.0 * NORM_SCALE * np.eye(4)
        return phi_full, J, H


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


def _axis_of(jm: Any) -> np.ndarray | None:
    """The axis (3,) of a revolute/continuous joint model, or None."""
    short = jm.shortname()
    for suffix, e in (("X", 0), ("Y", 1), ("Z", 2)):
        if short in (f"JointModelR{suffix}", f"JointModelRUB{suffix}"):
            return np.eye(3)[e]
    if short in ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned"):
        return np.asarray(jm.extract().axis, dtype=float)
    return None


def _pieces(pin: Any, jm: Any, name: str, override: JointOverride | None,
            composite_names: Mapping[str, Sequence[str]]) -> list[tuple[Any, Any, str, Callable]]:
    """How joint ``jm`` (named ``name``) is rebuilt: [(joint model, placement after the previous
    piece (the first: after the joint's own placement), name, q-converter)], where each converter
    maps the old joint's configuration slice to this piece's."""
    eye = pin.SE3.Identity()
    short = jm.shortname()
    ident = lambda lo, hi: (lambda qj: qj[lo:hi])  # noqa: E731
    if override is not None and override.kind == "ball":
        axis = _axis_of(jm)

        def as_quat(qj: np.ndarray) -> np.ndarray:
            if axis is None:
                return np.array([0.0, 0.0, 0.0, 1.0])
            th = float(qj[0]) if qj.size == 1 else math.atan2(float(qj[1]), float(qj[0]))
            return np.concatenate([math.sin(th / 2) * axis, [math.cos(th / 2)]])
        return [(pin.JointModelSpherical(), eye, name, as_quat)]
    if override is not None and override.kind == "universal":
        assert override.axes is not None
        a1, a2 = (np.asarray(a, dtype=float) for a in override.axes)
        return [(pin.JointModelRevoluteUnaligned(a1), eye, f"{name}.1", lambda qj: np.zeros(1)),
                (pin.JointModelRevoluteUnaligned(a2), eye, f"{name}.2", lambda qj: np.zeros(1))]
    if short == "JointModelFreeFlyer":
        return [(pin.JointModelPX(), eye, f"{name}.x", ident(0, 1)), (pin.JointModelPY(), eye, f"{name}.y", ident(1, 2)),
                (pin.JointModelPZ(), eye, f"{name}.z", ident(2, 3)), (pin.JointModelSpherical(), eye, name, ident(3, 7))]
    if short == "JointModelTranslation":
        return [(pin.JointModelPX(), eye, f"{name}.x", ident(0, 1)), (pin.JointModelPY(), eye, f"{name}.y", ident(1, 2)),
                (pin.JointModelPZ(), eye, f"{name}.z", ident(2, 3))]
    if short == "JointModelPlanar":
        return [(pin.JointModelPX(), eye, f"{name}.x", ident(0, 1)), (pin.JointModelPY(), eye, f"{name}.y", ident(1, 2)),
                (pin.JointModelRUBZ(), eye, f"{name}.theta", ident(2, 4))]
    if short == "JointModelSphericalZYX":
        def zyx(qj: np.ndarray) -> np.ndarray:
            R = pin.utils.rotate("z", qj[0]) @ pin.utils.rotate("y", qj[1]) @ pin.utils.rotate("x", qj[2])
            return np.asarray(pin.Quaternion(R).coeffs(), dtype=float)
        return [(pin.JointModelSpherical(), eye, name, zyx)]
    if short == "JointModelUniversal":
        u = jm.extract()
        return [(pin.JointModelRevoluteUnaligned(np.asarray(u.axis1, dtype=float)), eye, f"{name}.1", ident(0, 1)),
                (pin.JointModelRevoluteUnaligned(np.asarray(u.axis2, dtype=float)), eye, f"{name}.2", ident(1, 2))]
    if short == "JointModelComposite":
        comp = jm.extract()
        given = list(composite_names.get(name, ()))
        out: list[tuple[Any, Any, str, Callable]] = []
        off = 0
        for k in range(comp.njoints):
            sub = comp.joints[k]
            sub_name = given[k] if k < len(given) else f"{name}.{k + 1}"
            nq = sub.nq
            for i, (p_jm, p_M, p_name, p_conv) in enumerate(_pieces(pin, sub, sub_name, None, composite_names)):
                conv = (lambda c, o, n: (lambda qj: c(qj[o:o + n])))(p_conv, off, nq)
                out.append((p_jm, comp.jointPlacements[k] * p_M if i == 0 else p_M, p_name, conv))
            off += nq
        return out
    return [(jm, eye, name, ident(0, jm.nq))]


def needs_split(model: Any, overrides: Mapping[str, JointOverride]) -> bool:
    """Whether :func:`split_joints` changes ``model``."""
    keep = set().union(*KINDS.values())
    return any(model.joints[j].shortname() not in keep for j in range(1, model.njoints)) or any(
        o.kind in ("ball", "universal") for o in overrides.values())


def split_joints(pin: Any, model: Any, visual: Any, overrides: Mapping[str, JointOverride] | None = None,
                 composite_names: Mapping[str, Sequence[str]] | None = None, *, geometry: Sequence[Any] = ()
                 ) -> tuple[Any, Any, Callable[[np.ndarray], np.ndarray]]:
    """``model`` rebuilt with one supported joint per Pinocchio joint (module docstring), ball /
    universal ``overrides`` applied; frames, bodies, visual geometry and reference configurations
    carried over.  Returns ``(model, visual, convert)``, ``convert`` mapping a configuration of
    the old model to the new one (``geometry``: more geometry models, e.g. the collision one, carried
    over like ``visual``, in place).  The kinematics are unchanged (every frame at the same place for
    corresponding configurations; ``tests/mechanism/test_joint_types.py`` checks it).  A model
    that needs nothing is returned as is."""
    overrides = dict(overrides or {})
    composite_names = dict(composite_names or {})
    if not needs_split(model, overrides):
        return model, visual, lambda qp: np.asarray(qp, dtype=float)
    new = pin.Model()
    new.name = model.name
    jmap = {0: 0}
    convs: list[tuple[int, int, Callable]] = []  # (old idx_q, old nq, converter) per new joint
    extra_frames: dict[int, list[tuple[str, int]]] = {}  # old joint -> its pieces but the last
    for j in range(1, model.njoints):
        jm = model.joints[j]
        name = model.names[j]
        pieces = _pieces(pin, jm, name, overrides.get(name), composite_names)
        short_old = jm.shortname()
        parent = jmap[model.parents[j]]
        lo_old = np.asarray(model.lowerPositionLimit[jm.idx_q:jm.idx_q + jm.nq], dtype=float)
        hi_old = np.asarray(model.upperPositionLimit[jm.idx_q:jm.idx_q + jm.nq], dtype=float)
        for i, (p_jm, p_M, p_name, conv) in enumerate(pieces):
            M = model.jointPlacements[j] * p_M if i == 0 else p_M
            nq_p, nv_p = p_jm.nq, p_jm.nv
            short = p_jm.shortname()
            if short == "JointModelSpherical":
                lo, hi = -QUATERNION_BOUND * np.ones(4), QUATERNION_BOUND * np.ones(4)
            elif name in overrides or short.startswith("JointModelRUB"):
                lo, hi = -np.inf * np.ones(nq_p), np.inf * np.ones(nq_p)
                if short.startswith("JointModelRUB"):
                    lo, hi = -1.01 * np.ones(nq_p), 1.01 * np.ones(nq_p)
            elif short_old == "JointModelFreeFlyer":  # no range (Pinocchio's MJCF parser writes +-1.01 m)
                lo, hi = -np.inf * np.ones(nq_p), np.inf * np.ones(nq_p)
            else:  # a 1-DoF piece of a split joint: its own slice of the old limits
                sl = conv(np.arange(jm.nq, dtype=float)).astype(int) if jm.nq > 1 else np.array([0])
                lo, hi = lo_old[sl], hi_old[sl]
            jid = new.addJoint(parent, p_jm, M, p_name, np.zeros(nv_p), np.zeros(nv_p), lo, hi)
            convs.append((jm.idx_q, jm.nq, conv))
            if i < len(pieces) - 1:
                new.appendBodyToJoint(jid, pin.Inertia.Zero(), pin.SE3.Identity())
                extra_frames.setdefault(j, []).append((p_name, jid))
            parent = jid
        new.appendBodyToJoint(parent, model.inertias[j], pin.SE3.Identity())
        jmap[j] = parent
    fmap = {0: 0}
    for i in range(1, model.nframes):
        f = model.frames[i]
        parent_frame = fmap[int(f.parentFrame)]
        pj = int(f.parentJoint)
        fname = f.name
        if f.type == pin.FrameType.JOINT and f.name == model.names[pj]:
            fname = new.names[jmap[pj]]  # a composite's frame takes its last joint's name
            # the pieces' joint frames first, in chain order (Pinocchio's reduced model needs each
            # joint frame's parent frame on the parent joint)
            for p_name, jid in extra_frames.pop(pj, []):
                parent_frame = int(new.addFrame(pin.Frame(p_name, jid, parent_frame, pin.SE3.Identity(),
                                                          pin.FrameType.JOINT), False))
        fr = pin.Frame(fname, jmap[pj], parent_frame, f.placement, f.type, f.inertia)
        fmap[i] = int(new.addFrame(fr, False))
    for pieces in extra_frames.values():  # joints without a frame of their own
        for p_name, jid in pieces:
            new.addFrame(pin.Frame(p_name, jid, 0, pin.SE3.Identity(), pin.FrameType.JOINT), False)

    def convert(qp: np.ndarray) -> np.ndarray:
        qp = np.asarray(qp, dtype=float)
        return np.concatenate([np.atleast_1d(conv(qp[a:a + n])) for a, n, conv in convs])

    for entry in list(model.referenceConfigurations):
        new.referenceConfigurations[entry.key()] = convert(np.asarray(entry.data()))
    for gmod in ([visual] if visual is not None else []) + list(geometry):
        for g in gmod.geometryObjects:
            g.parentJoint = jmap[int(g.parentJoint)]
            g.parentFrame = fmap[int(g.parentFrame)]
    return new, visual, convert
