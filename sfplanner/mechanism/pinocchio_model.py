"""Closed-chain mechanisms from a URDF or MJCF tree plus a YAML file, through Pinocchio.

The kinematic tree comes from the model file; the YAML file (:mod:`.spec`) closes the loops
and names the actuators.  :class:`Mechanism` then provides the interface the planning engine
consumes (the same as :class:`~sfplanner.mechanism.implicit.ImplicitMechanism`):

* ``q`` holds one coordinate per joint, in Pinocchio's velocity order (``names``); a continuous
  joint is one angle here and ``(cos, sin)`` in Pinocchio (:meth:`Mechanism.to_pinocchio`).
* ``Phi`` stacks, for every loop, the selected components of the translation difference
  ``p_a - p_b`` of its two frames (world axes) and of ``log3(R_a^T R_b)`` (rotation).
* ``Phi_q`` comes from frame Jacobians (``LOCAL_WORLD_ALIGNED``); the second derivatives
  from Pinocchio's kinematic Hessians (translation) plus the exact derivative of ``Jlog3``
  (rotation).  All are exact everywhere, not only at closure.
"""
from __future__ import annotations

import difflib
import logging
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .._jit import njit
from ..errors import MechanismError
from .spec import COMPONENTS, LoopSpec, MechanismSpec, error, read_spec

log = logging.getLogger("sfplanner.mechanism")

TWO_PI = 2.0 * math.pi
#: A revolute joint whose limits span at least this much is a periodic coordinate.
PERIODIC_SPAN = TWO_PI - 1e-4
#: Limits beyond this magnitude are treated as infinite (URDF parsers use huge numbers).
INFINITE_LIMIT = 1e10
#: A loop row whose value and gradient stay below this at random configurations is identically zero.
ZERO_ROW_TOL = 1e-10

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_CONTINUOUS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ", "JointModelRevoluteUnboundedUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
_UNSUPPORTED_HINT = {
    "JointModelFreeFlyer": "floating joints are out of scope: fix the root to the world (remove the floating "
                           "joint) and describe a moving base with prismatic/revolute joints",
    "JointModelPlanar": "planar joints are out of scope: replace it by prismatic x, prismatic y and a revolute",
    "JointModelSpherical": "model a spherical joint as three revolute joints with concurrent axes",
    "JointModelSphericalZYX": "model a spherical joint as three revolute joints with concurrent axes",
    "JointModelTranslation": "model it as three prismatic joints",
}


class MechanismWarning(UserWarning):
    """Something was loaded in a degraded way (e.g. meshes missing); the mechanism is usable."""


# ---------------------------------------------------------------------------------------------
# SO(3) helpers: the inverse right Jacobian of exp (= pin.Jlog3) and its derivative.
@njit
def _translation_rows(pos, ta, tb, tc, trows, sc, phi):
    """phi[row] = sc (p_a - p_b)[axis] for each translational row (pos (nf, 3))."""
    for t in range(trows.shape[0]):
        phi[trows[t]] = sc * (pos[ta[t], tc[t]] - pos[tb[t], tc[t]])


@njit
def _translation_rows_j(pos, Jf, ta, tb, tc, trows, sc, phi, J):
    """:func:`_translation_rows` and their Jacobian rows from the frame Jacobians Jf (nf, 6, nv)."""
    _translation_rows(pos, ta, tb, tc, trows, sc, phi)
    nv = Jf.shape[2]
    for t in range(trows.shape[0]):
        a, b, c, row = ta[t], tb[t], tc[t], trows[t]
        for j in range(nv):
            J[row, j] = sc * (Jf[a, c, j] - Jf[b, c, j])


@njit
def _translation_rows_jh(pos, Jf, Hraw, ta, tb, tc, trows, sc, phi, J, H):
    """:func:`_translation_rows_j` and the Hessian rows, Hraw[f, k, j, a] = dJ_f[a, j]/dq_k."""
    _translation_rows_j(pos, Jf, ta, tb, tc, trows, sc, phi, J)
    nv = Jf.shape[2]
    for t in range(trows.shape[0]):
        a, b, c, row = ta[t], tb[t], tc[t], trows[t]
        for j in range(nv):
            for k in range(nv):
                H[row, j, k] = sc * (Hraw[a, k, j, c] - Hraw[b, k, j, c])


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


_E_SKEW = np.array([_skew(e) for e in np.eye(3)])  # [e_m]x, m = 0..2


def _jlog3_coeffs(t: float) -> tuple[float, float]:
    """f(t) and f'(t)/t for Jlog3(theta) = I + S/2 + f(|theta|) S^2, S = [theta]x."""
    if t < 0.3:  # Taylor series (the closed form of f'/t cancels catastrophically near 0)
        t2 = t * t
        f = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)))
        g = 1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0 + t2 / 5987520.0))
        return f, g
    half = 0.5 * t
    cot = math.cos(half) / math.sin(half)
    csc2 = 1.0 / math.sin(half) ** 2
    f = 1.0 / (t * t) - cot / (2.0 * t)
    fp = -2.0 / t ** 3 + csc2 / (4.0 * t) + cot / (2.0 * t * t)
    return f, fp / t


def jlog3(theta: np.ndarray) -> np.ndarray:
    """d log3(R exp(w)) / dw at w = 0, for R = exp(theta): the inverse right Jacobian."""
    S = _skew(theta)
    f, _ = _jlog3_coeffs(float(np.linalg.norm(theta)))
    return np.eye(3) + 0.5 * S + f * (S @ S)


def jlog3_derivative(theta: np.ndarray) -> np.ndarray:
    """D[m] = d jlog3(theta) / d theta_m, shape (3, 3, 3)."""
    S = _skew(theta)
    f, g = _jlog3_coeffs(float(np.linalg.norm(theta)))
    S2 = S @ S
    return np.array([0.5 * _E_SKEW[m] + g * theta[m] * S2 + f * (_E_SKEW[m] @ S + S @ _E_SKEW[m])
                     for m in range(3)])


# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Loop:
    """A resolved loop closure: frame ids in the Pinocchio model and the kept components."""

    name: str
    frames: tuple[str, str]
    frame_ids: tuple[int, int]
    components: tuple[str, ...]
    field: str
    from_mjcf: bool


def _closest(name: str, choices: Sequence[str]) -> str:
    near = difflib.get_close_matches(name, list(choices), n=3, cutoff=0.5)
    if near:
        return f"did you mean {', '.join(repr(n) for n in near)}?"
    shown = list(choices)[:12]
    return f"known: {shown}{' ...' if len(choices) > 12 else ''}"


def _first_line(exc: BaseException) -> str:
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    msg = [ln for ln in lines if ln.lower().startswith("message:")]
    return (msg[0][len("message:"):].strip() if msg else (lines[0] if lines else type(exc).__name__))


class Mechanism:
    """A closed-chain mechanism built from a Pinocchio model and loop closures.

    Usually made by :func:`load_mechanism`.  It has the engine interface of
    :class:`~sfplanner.mechanism.implicit.ImplicitMechanism` (``nq, ne, actuated,
    unactuated, lower, upper, names, periodic, phi, jacobian, hessian, evaluate``) plus
    :meth:`complete`, :meth:`frame_positions`, :meth:`to_pinocchio` and the attributes
    ``pin_model``, ``visual_model``, ``source``, ``defaults``, ``home``, ``loops``,
    ``rows`` and ``redundant_rows``.
    """

    def __init__(
        self,
        model: Any,
        loops: Sequence[LoopSpec],
        actuated: Sequence[str],
        *,
        source: str | Path = "<model>",
        bounds: Mapping[str, tuple[float, float]] | None = None,
        visual_model: Any = None,
        defaults: Mapping[str, float] | None = None,
        home: Mapping[str, float] | np.ndarray | None = None,
        home_pinocchio: np.ndarray | None = None,
        mjcf_loops: Sequence[str] = (),
        phi_scale: float = 1.0,
        seed: int = 0,
    ) -> None:
        import pinocchio as pin

        self._pin = pin
        self.source = str(source)
        self.pin_model = model
        self.visual_model = visual_model
        self.defaults: dict[str, float] = dict(defaults or {})
        #: Factor on the translational rows of Phi (their length unit; rotation rows are radians).
        self.phi_scale = float(phi_scale)
        self._data = model.createData()
        src = self.source

        # -- coordinates: one per joint, in velocity order ------------------------------------
        joints = sorted(range(1, model.njoints), key=lambda j: model.joints[j].idx_v)
        names, kinds, lo, hi = [], [], [], []
        for j in joints:
            jm = model.joints[j]
            short = jm.shortname()
            jname = model.names[j]
            if short in _REVOLUTE:
                kind = "revolute"
            elif short in _CONTINUOUS:
                kind = "continuous"
            elif short in _PRISMATIC:
                kind = "prismatic"
            else:
                hint = _UNSUPPORTED_HINT.get(short, "use revolute, continuous or prismatic joints only")
                raise MechanismError(f"{src}: joint {jname!r} has unsupported type {short}: {hint}")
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
        self.nq = len(names)
        self.names: tuple[str, ...] = tuple(names)
        self.joint_kinds: tuple[str, ...] = tuple(kinds)
        for jname, (a, b) in (bounds or {}).items():
            if jname not in self.names:
                raise error(src, f"bounds.{jname}", f"unknown joint {jname!r}; {_closest(jname, self.names)}",
                            "use a joint name of the model (see Mechanism.names)")
            k = self.names.index(jname)
            lo[k], hi[k] = float(a), float(b)
        self.lower = np.array(lo, dtype=float)
        self.upper = np.array(hi, dtype=float)
        span = self.upper - self.lower
        periodic = [k for k in range(self.nq)
                    if kinds[k] != "prismatic" and (kinds[k] == "continuous" and not np.isfinite(span[k])
                                                    or span[k] >= PERIODIC_SPAN)]
        self.periodic = np.array(periodic, dtype=int)
        bad = [self.names[k] for k in range(self.nq) if not self.lower[k] < self.upper[k]]
        if bad:
            raise error(src, f"bounds.{bad[0]}", f"joint {bad[0]!r} has an empty range "
                        f"[{self.lower[self.names.index(bad[0])]}, {self.upper[self.names.index(bad[0])]}]",
                        "widen its URDF limits or override them under 'bounds'")

        # Pinocchio configuration layout.
        idx_q = np.array([model.joints[j].idx_q for j in joints])
        is_cont = np.array([k == "continuous" for k in kinds])
        self._plain_v = np.nonzero(~is_cont)[0]
        self._plain_q = idx_q[~is_cont]
        self._cont_v = np.nonzero(is_cont)[0]
        self._cos_q = idx_q[is_cont]
        self._sin_q = idx_q[is_cont] + 1
        self._pin_nq = int(model.nq)
        if model.nv != self.nq:
            raise MechanismError(f"{src}: Pinocchio model has nv = {model.nv} but {self.nq} joints were read")

        # -- loops -------------------------------------------------------------------------------
        frame_names = [f.name for f in model.frames]
        resolved: list[Loop] = []
        for lp in loops:
            assert lp.frames is not None and lp.constrain is not None
            ids = []
            for k, fname in enumerate(lp.frames):
                if not model.existFrame(fname):
                    raise error(src, f"{lp.field}.frames", f"loop {lp.name!r}: unknown frame {fname!r}; "
                                f"{_closest(fname, frame_names)}",
                                "name a link (or fixed-joint child link) of the model")
                ids.append(int(model.getFrameId(fname)))
            resolved.append(Loop(lp.name, lp.frames, (ids[0], ids[1]), lp.constrain, lp.field,
                                 lp.name in set(mjcf_loops)))
        if not resolved:
            raise MechanismError(f"{src}: field 'loops': no loop closures: this is an open chain. Fix: add "
                                 "loops (YAML 'loops:' or MJCF <equality><connect>)")
        self._set_loops(resolved)

        # -- redundancy and rank at random configurations --------------------------------------
        rng = np.random.default_rng(seed)
        samples = [self._random_q(rng) for _ in range(4)]
        vals = np.array([self.evaluate(q, 1)[0] for q in samples])
        jacs = np.array([self.evaluate(q, 1)[1] for q in samples])
        zero_grad = np.all(np.abs(jacs) < ZERO_ROW_TOL, axis=(0, 2))
        zero_val = np.all(np.abs(vals) < ZERO_ROW_TOL, axis=0)
        self.redundant_rows: tuple[str, ...] = ()
        drop: dict[str, list[str]] = {}
        for i, (li, comp) in enumerate(self._row_info):
            lp = self.loops_resolved[li]
            if zero_grad[i] and not zero_val[i]:
                raise error(src, f"{lp.field}", f"loop {lp.name!r}: component {comp!r} does not depend on any "
                            f"joint and is {vals[0, i]:+.3g}, so the loop can never close",
                            "check the frames of the loop, and any 'locked' values (they must keep the loop "
                            "closable)")
            if zero_grad[i] and zero_val[i]:
                drop.setdefault(lp.name, []).append(comp)
        if drop:
            urdf_loops = [lp for lp in self.loops_resolved if lp.name in drop and not lp.from_mjcf]
            if urdf_loops:
                lp = urdf_loops[0]
                keep = [c for c in lp.components if c not in drop[lp.name]]
                raise error(src, f"{lp.field}.constrain",
                            f"loop {lp.name!r}: component(s) {drop[lp.name]} of frames {list(lp.frames)} are "
                            "identically zero (a redundant row: the loop is planar)",
                            f"use constrain: [{', '.join(keep)}]" if keep else "remove the loop")
            self.redundant_rows = tuple(f"{n}.{c}" for n, cs in drop.items() for c in cs)
            log.info("%s: dropping identically-zero loop rows %s", src, list(self.redundant_rows))
            kept = []
            for lp in self.loops_resolved:
                comps = tuple(c for c in lp.components if c not in drop.get(lp.name, []))
                if comps:
                    kept.append(Loop(lp.name, lp.frames, lp.frame_ids, comps, lp.field, lp.from_mjcf))
            self._set_loops(kept)
            jacs = np.array([self.evaluate(q, 1)[1] for q in samples])
        self.ne = len(self._row_info)
        if self.ne >= self.nq:
            raise MechanismError(f"{src}: field 'loops': {self.ne} loop equations for {self.nq} joints leave no "
                                 "mobility. Fix: constrain fewer components (e.g. [x, y] for planar loops)")
        ranks = [np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, np.abs(J).max())) for J in jacs]
        if max(ranks) < self.ne:
            dep = self._dependent_rows(jacs[int(np.argmax(ranks))], max(ranks))
            lp = self.loops_resolved[self._row_info[dep[0]][0]]
            raise error(src, f"{lp.field}.constrain",
                        f"the loop equations are dependent: Phi_q has rank {max(ranks)} < {self.ne} at every "
                        f"sampled configuration; rows {[self.rows[i] for i in dep]} are combinations of the others",
                        f"remove component(s) {[self._row_info[i][1] for i in dep]} from the constrain list "
                        f"of loop {lp.name!r}")
        d = self.nq - self.ne
        self.mobility = d

        # -- actuation ----------------------------------------------------------------------------
        act = []
        for a in actuated:
            if a not in self.names:
                raise error(src, "actuated", f"unknown joint {a!r}; {_closest(a, self.names)}",
                            "list joint names of the model (locked joints cannot be actuated)")
            act.append(self.names.index(a))
        if len(act) != d:
            raise error(src, "actuated",
                        f"{len(act)} actuated joint(s) {list(actuated)} but the mobility is {d} "
                        f"({self.nq} joints - {self.ne} independent loop equations)",
                        f"name exactly {d} actuated joint(s), one per degree of freedom (only non-redundant "
                        "actuation is supported)")
        self.actuated = np.array(act, dtype=int)
        mask = np.ones(self.nq, dtype=bool)
        mask[self.actuated] = False
        self.unactuated = np.nonzero(mask)[0]

        # -- home configuration ----------------------------------------------------------------
        self.home: np.ndarray | None = None
        if home_pinocchio is not None:
            home = self.from_pinocchio(home_pinocchio)
        if home is not None and len(home):
            if isinstance(home, Mapping):
                q0 = self._default_guess()
                for k, v in home.items():
                    if k not in self.names:
                        raise error(src, f"home.{k}", f"unknown joint {k!r}; {_closest(k, self.names)}",
                                    "use joint names of the model")
                    q0[self.names.index(k)] = float(v)
            else:
                q0 = np.asarray(home, dtype=float).copy()
            try:
                qh = self.complete(guess=q0)
            except MechanismError as exc:
                raise error(src, "home", f"no assembly found near the home configuration ({exc})",
                            "give home values closer to an assembled configuration") from None
            J = self.jacobian(qh)
            r = np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, np.abs(J).max()))
            if r < self.ne:
                dep = self._dependent_rows(J, r)
                raise error(src, "home", f"Phi_q is rank deficient ({r} < {self.ne}) at the home configuration; "
                            f"rows {[self.rows[i] for i in dep]} are dependent there",
                            "move home away from this C-space singularity, or drop those components from "
                            "constrain")
            self.home = qh

    # -- setup helpers ---------------------------------------------------------------------------
    def _set_loops(self, loops: list[Loop]) -> None:
        self.loops_resolved: tuple[Loop, ...] = tuple(loops)
        self.loops: tuple[str, ...] = tuple(lp.name for lp in loops)
        info = [(li, c) for li, lp in enumerate(loops) for c in lp.components]
        self._row_info = info
        self.rows: tuple[str, ...] = tuple(f"{loops[li].name}.{c}" for li, c in info)
        self._frame_ids = sorted({f for lp in loops for f in lp.frame_ids})
        slot = {f: i for i, f in enumerate(self._frame_ids)}
        # Translational rows: (slot_a, slot_b, axis); rotational loops: (slot_a, slot_b, axes, row0).
        tr_a, tr_b, tr_c, tr_rows = [], [], [], []
        rot: list[tuple[int, int, list[int], list[int]]] = []
        for i, (li, c) in enumerate(info):
            lp = loops[li]
            k = COMPONENTS.index(c)
            if k < 3:
                tr_a.append(slot[lp.frame_ids[0]])
                tr_b.append(slot[lp.frame_ids[1]])
                tr_c.append(k)
                tr_rows.append(i)
        for li, lp in enumerate(loops):
            axes = [COMPONENTS.index(c) - 3 for c in lp.components if COMPONENTS.index(c) >= 3]
            if axes:
                rows = [i for i, (lj, c) in enumerate(info) if lj == li and COMPONENTS.index(c) >= 3]
                rot.append((slot[lp.frame_ids[0]], slot[lp.frame_ids[1]], axes, rows))
        self._tr = (np.array(tr_a, int), np.array(tr_b, int), np.array(tr_c, int), np.array(tr_rows, int))
        self._rot = rot
        self._ne_rows = len(info)

    def _random_q(self, rng: np.random.Generator) -> np.ndarray:
        lo = np.where(np.isfinite(self.lower), self.lower, np.minimum(-math.pi, self.upper - TWO_PI))
        hi = np.where(np.isfinite(self.upper), self.upper, np.maximum(math.pi, lo + TWO_PI))
        return rng.uniform(lo, hi)

    def _default_guess(self) -> np.ndarray:
        lo, hi = self.lower, self.upper
        with np.errstate(invalid="ignore"):
            mid = 0.5 * (lo + hi)
        mid = np.where(np.isfinite(lo) & np.isfinite(hi), mid, 0.0)
        mid = np.where(np.isfinite(lo) & ~np.isfinite(hi), np.maximum(lo, 0.0), mid)
        mid = np.where(~np.isfinite(lo) & np.isfinite(hi), np.minimum(hi, 0.0), mid)
        return np.where(np.isin(np.arange(self.nq), self.periodic), np.clip(0.0, lo, hi), mid)

    def _dependent_rows(self, J: np.ndarray, rank: int) -> list[int]:
        from scipy.linalg import qr

        _, _, piv = qr(J.T, pivoting=True, mode="economic")
        return sorted(int(i) for i in piv[rank:])

    # -- coordinates -------------------------------------------------------------------------------
    def to_pinocchio(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (``pin_model.nq``) of ``q``: continuous joints as (cos, sin)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise MechanismError(f"{self.source}: q must have shape ({self.nq},), got {q.shape}")
        qp = np.empty(self._pin_nq)
        qp[self._plain_q] = q[self._plain_v]
        c = q[self._cont_v]
        qp[self._cos_q] = np.cos(c)
        qp[self._sin_q] = np.sin(c)
        return qp

    def from_pinocchio(self, qp: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_pinocchio` (continuous angles in (-pi, pi])."""
        qp = np.asarray(qp, dtype=float)
        if qp.shape != (self._pin_nq,):
            raise MechanismError(f"{self.source}: Pinocchio q must have shape ({self._pin_nq},), got {qp.shape}")
        q = np.empty(self.nq)
        q[self._plain_v] = qp[self._plain_q]
        q[self._cont_v] = np.arctan2(qp[self._sin_q], qp[self._cos_q])
        return q

    # -- equations -------------------------------------------------------------------------------
    def evaluate(self, q: np.ndarray, order: int = 1) -> tuple[np.ndarray, ...]:
        """``(phi,)``, ``(phi, J)`` or ``(phi, J, H)`` for ``order`` 0, 1, 2 from one kinematics pass."""
        if order not in (0, 1, 2):
            raise ValueError(f"evaluate: order must be 0, 1 or 2, got {order!r}")
        pin = self._pin
        m, d = self.pin_model, self._data
        qp = self.to_pinocchio(q)
        if not math.isfinite(qp.sum()):
            from ..errors import NumericalError

            raise NumericalError(f"{self.source}: non-finite configuration q = {np.asarray(q)}")
        if order == 0:
            pin.forwardKinematics(m, d, qp)
        else:
            pin.computeJointJacobians(m, d, qp)
            if order >= 2:
                pin.computeJointKinematicHessians(m, d)
        fids = self._frame_ids
        placements = [pin.updateFramePlacement(m, d, f) for f in fids]
        pos = np.array([M.translation for M in placements])
        ta, tb, tc, trows = self._tr
        sc = self.phi_scale
        ne, nv = self._ne_rows, self.nq
        phi = np.empty(ne)
        if order == 0:
            _translation_rows(pos, ta, tb, tc, trows, sc, phi)
        rot_data = []
        for sa, sb, axes, rows in self._rot:
            Ra, Rb = placements[sa].rotation, placements[sb].rotation
            theta = pin.log3(Ra.T @ Rb)
            phi[rows] = theta[axes]
            rot_data.append((theta, Rb))
        if order == 0:
            return (phi,)
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        Jf = np.array([pin.getFrameJacobian(m, d, f, LWA) for f in fids])  # (nf, 6, nv)
        J = np.empty((ne, nv))
        if order == 1:
            _translation_rows_j(pos, Jf, ta, tb, tc, trows, sc, phi, J)
        rot_jac = []
        for (sa, sb, axes, rows), (theta, Rb) in zip(self._rot, rot_data):
            W = Jf[sb, 3:] - Jf[sa, 3:]
            A = jlog3(theta)
            AB = A @ Rb.T
            JR = AB @ W
            J[rows] = JR[axes]
            rot_jac.append((A, AB, W, JR))
        if order == 1:
            return phi, J
        # Pinocchio 4.1.0 hands back Eigen's column-major (6, nv, nv) buffer seen with C strides: its
        # C-order memory is the F-order tensor, i.e. the C-order (nv, nv, 6) one.  Hraw[f, k, j, a] =
        # dJ_f[a, j]/dq_k.
        Hraw = np.array([pin.getFrameKinematicHessian(m, d, f, LWA) for f in fids]).reshape(len(fids), nv, nv, 6)
        H = np.empty((ne, nv, nv))
        _translation_rows_jh(pos, Jf, Hraw, ta, tb, tc, trows, sc, phi, J, H)
        if self._rot:
            Hf = Hraw.transpose(0, 3, 2, 1)  # Hf[f, a, j, k] = dJ_f[a, j]/dq_k
        for (sa, sb, axes, rows), (theta, Rb), (A, AB, W, JR) in zip(self._rot, rot_data, rot_jac):
            dA = np.einsum("mab,mk->kab", jlog3_derivative(theta), JR)
            BW = Rb.T @ W
            t1 = np.einsum("kab,bj->ajk", dA, BW)
            C = np.cross(Jf[sb, 3:].T[None, :, :], W.T[:, None, :])  # C[j, k] = w2_k x W_j
            t2 = -np.einsum("ab,jkb->ajk", AB, C)
            t3 = np.einsum("ab,bjk->ajk", AB, Hf[sb, 3:] - Hf[sa, 3:])
            H[rows] = (t1 + t2 + t3)[axes]
        return phi, J, H

    def phi(self, q: np.ndarray) -> np.ndarray:
        """Loop-closure residual Phi(q), shape (ne,)."""
        return self.evaluate(q, 0)[0]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Phi_q(q), shape (ne, nq)."""
        return self.evaluate(q, 1)[1]

    def hessian(self, q: np.ndarray) -> np.ndarray:
        """H[i, j, k] = d^2 Phi_i / dq_j dq_k, shape (ne, nq, nq)."""
        return self.evaluate(q, 2)[2]

    # -- configurations ----------------------------------------------------------------------------
    def _index(self, key: Any, what: str) -> int:
        if isinstance(key, (str, np.str_)):
            if key not in self.names:
                raise MechanismError(f"{self.source}: {what}: unknown joint {key!r}; {_closest(str(key), self.names)}."
                                     " Fix: use names from Mechanism.names")
            return self.names.index(str(key))
        try:
            k = int(key)
        except (TypeError, ValueError):
            raise MechanismError(f"{self.source}: {what}: expected a joint name or index, got {key!r}") from None
        if k != key or not 0 <= k < self.nq:
            raise MechanismError(f"{self.source}: {what}: index {key!r} out of range 0..{self.nq - 1}")
        return k

    def complete(
        self,
        fixed: Mapping[str | int, float] | None = None,
        guess: np.ndarray | Mapping[str | int, float] | None = None,
        *,
        tol: float = 1e-10,
        max_iter: int = 60,
    ) -> np.ndarray:
        """Newton onto Phi(q) = 0 with the coordinates in ``fixed`` held at their values.

        ``guess`` (an array, or a mapping name -> value completed with :attr:`home` or zeros) picks
        the branch (working/assembly mode); each step is the minimum-norm correction of the free
        coordinates.  Raises :class:`MechanismError` if it does not converge.
        """
        base = self.home.copy() if getattr(self, "home", None) is not None else self._default_guess()
        if guess is None:
            q = base
        elif isinstance(guess, Mapping):
            q = base
            for k, v in guess.items():
                q[self._index(k, "complete(guess=...)")] = float(v)
        else:
            q = np.array(guess, dtype=float).reshape(-1)
            if q.shape != (self.nq,):
                raise MechanismError(f"{self.source}: complete(guess=...) must have {self.nq} entries "
                                     f"({list(self.names)}), got {q.size}")
        held = np.zeros(self.nq, dtype=bool)
        for k, v in (fixed or {}).items():
            i = self._index(k, "complete(fixed=...)")
            q[i] = float(v)
            held[i] = True
        if not np.isfinite(q).all():
            raise MechanismError(f"{self.source}: complete(): guess/fixed contain non-finite values")
        free = np.nonzero(~held)[0]
        if free.size == 0:
            raise MechanismError(f"{self.source}: complete(): every coordinate is fixed; nothing to solve")
        res = math.inf
        for _ in range(max_iter):
            phi, J = self.evaluate(q, 1)
            res = float(np.abs(phi).max())
            if res < tol:
                return q
            dq, *_ = np.linalg.lstsq(J[:, free], -phi, rcond=None)
            step = float(np.abs(dq).max())
            if step > 0.5:
                dq *= 0.5 / step
            q[free] += dq
        worst = self.rows[int(np.argmax(np.abs(self.phi(q))))]
        held_names = {self.names[i]: float(q[i]) for i in np.nonzero(held)[0]}
        raise MechanismError(
            f"{self.source}: complete(): Newton did not converge in {max_iter} iterations (max |Phi| = {res:.3g}, "
            f"worst row {worst}) with fixed {held_names}. Fix: the fixed values may be unreachable; give a guess "
            "closer to an assembled configuration (e.g. from a pose helper) or fix fewer coordinates")

    def frame_positions(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World position (xyz) of every frame of the model at ``q`` (for plots and checks)."""
        pin = self._pin
        pin.forwardKinematics(self.pin_model, self._data, self.to_pinocchio(q))
        pin.updateFramePlacements(self.pin_model, self._data)
        out: dict[str, np.ndarray] = {}
        for i, f in enumerate(self.pin_model.frames):
            if f.name != "universe" and f.name not in out:
                out[f.name] = np.array(self._data.oMf[i].translation)
        return out

    def det_phi_y(self, q: np.ndarray) -> float:
        """det(Phi_y): the forward-singularity function (columns of the unactuated joints)."""
        return float(np.linalg.det(self.jacobian(q)[:, self.unactuated]))

    def __repr__(self) -> str:
        act = [self.names[i] for i in self.actuated]
        return (f"Mechanism({Path(self.source).name!r}, nq={self.nq}, ne={self.ne}, actuated={act}, "
                f"loops={list(self.loops)})")


# ---------------------------------------------------------------------------------------------
# Loading
class _CaptureStderr:
    """Capture what C++ parsers (urdfdom's console bridge) print on file descriptor 2."""

    def __enter__(self) -> "_CaptureStderr":
        import os
        import sys
        import tempfile

        self.text = ""
        try:
            sys.stderr.flush()
            self._tmp = tempfile.TemporaryFile(mode="w+b")
            self._saved = os.dup(2)
            os.dup2(self._tmp.fileno(), 2)
        except (OSError, ValueError, AttributeError):  # no real fd 2 (e.g. some notebooks)
            self._saved = None
        return self

    def __exit__(self, *exc: Any) -> None:
        import os

        if self._saved is None:
            return
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._tmp.seek(0)
        self.text = self._tmp.read().decode("utf-8", "replace")
        self._tmp.close()


def _wrap_parse(src: Path, fieldname: str, fn, *args):
    cap = _CaptureStderr()
    try:
        with cap:
            out = fn(*args)
    except MechanismError:
        raise
    except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with C++ context
        detail = _first_line(exc).rstrip(".")
        errs = [ln.strip() for ln in cap.text.splitlines() if ln.strip() and not ln.strip().startswith("at line")]
        if errs:
            detail += f" ({errs[0].removeprefix('Error:').strip()})"
        raise error(src, fieldname, f"Pinocchio could not read {Path(args[0]).name}: {detail}",
                    "check that the model file is well-formed (valid XML, known joint types, existing links)"
                    ) from None
    if cap.text.strip():
        import sys

        sys.stderr.write(cap.text)
    return out


def _check_joint_types(model: Any, src: Path, fieldname: str) -> None:
    for j in range(1, model.njoints):
        short = model.joints[j].shortname()
        if short in _REVOLUTE | _CONTINUOUS | _PRISMATIC:
            continue
        hint = _UNSUPPORTED_HINT.get(short, "use revolute, continuous or prismatic joints only")
        raise error(src, fieldname, f"joint {model.names[j]!r} has unsupported type {short}", hint)


def _mjcf_default_joint_pos(xml_path: Path) -> dict[str, np.ndarray]:
    """Joints whose ``pos`` comes from a ``<default>`` class (not written on the joint itself)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(str(xml_path)).getroot()
    classes: dict[str, dict[str, str]] = {}

    def walk_defaults(elem: Any, inherited: dict[str, str], name: str) -> None:
        attrs = dict(inherited)
        j = elem.find("joint")
        if j is not None:
            attrs.update(j.attrib)
        classes[name] = attrs
        for child in elem.findall("default"):
            walk_defaults(child, attrs, child.get("class", name))

    for top in root.findall("default"):
        walk_defaults(top, {}, top.get("class", "main"))
    out: dict[str, np.ndarray] = {}

    def walk_bodies(elem: Any, childclass: str) -> None:
        for body in elem.findall("body"):
            cc = body.get("childclass", childclass)
            for j in body.findall("joint"):
                if "pos" in j.attrib or j.get("name") is None:
                    continue
                pos = classes.get(j.get("class", cc), {}).get("pos")
                if pos is not None:
                    v = np.array([float(t) for t in pos.split()])
                    if v.shape == (3,) and np.abs(v).max() > 0:
                        out[j.get("name")] = v
            walk_bodies(body, cc)

    for wb in root.findall("worldbody"):
        walk_bodies(wb, "main")
    return out


def _fix_mjcf_joint_offsets(pin: Any, model: Any, constraints: Sequence[Any], xml_path: Path) -> list[str]:
    """Re-apply joint ``pos`` inherited from MJCF defaults, which Pinocchio 4.1.0's parser drops.

    The joint axis is moved to ``pos`` in its body; everything placed relative to the joint
    (body frame, child joints, inertia, constraint anchors) is shifted back by ``pos`` so that
    bodies stay where they are at q = 0.  Applied only where the body frame shows the offset
    missing, so a fixed parser is left alone.  Returns the corrected joint names.
    """
    try:
        offsets = _mjcf_default_joint_pos(xml_path)
    except Exception:  # the file parsed in Pinocchio; a failure here only skips the fix
        return []
    fixed: list[str] = []
    for jname, o in offsets.items():
        if not model.existJointName(jname):
            continue
        j = int(model.getJointId(jname))
        body_frames = [i for i, f in enumerate(model.frames)
                       if f.parentJoint == j and str(f.type).endswith("BODY")]
        if not body_frames or np.abs(model.frames[body_frames[0]].placement.translation).max() > 1e-12:
            continue
        shift = pin.SE3(np.eye(3), -o)
        model.jointPlacements[j] = model.jointPlacements[j] * pin.SE3(np.eye(3), o)
        for i, f in enumerate(model.frames):
            if f.parentJoint == j and not (str(f.type).endswith(".JOINT") and f.name == jname):
                f.placement = shift * f.placement
                model.frames[i] = f
        for c in range(1, model.njoints):
            if model.parents[c] == j:
                model.jointPlacements[c] = shift * model.jointPlacements[c]
        model.inertias[j] = shift.act(model.inertias[j])
        for con in constraints:
            if con.joint1_id == j:
                con.joint1_placement = shift * con.joint1_placement
            if con.joint2_id == j:
                con.joint2_placement = shift * con.joint2_placement
        fixed.append(jname)
    return fixed


def _body_name(model: Any, jid: int) -> str:
    for f in model.frames:
        if f.parentJoint == jid and str(f.type).endswith("BODY"):
            return f.name
    return model.names[jid]


def _joint_frame(model: Any, jid: int) -> int:
    """Id of the frame of joint ``jid`` (the universe frame for 0): the parent frame of its frames."""
    if jid == 0:
        return 0
    for i, f in enumerate(model.frames):
        if f.parentJoint == jid and str(f.type).endswith("JOINT") and f.name == model.names[jid]:
            return i
    return 0


def _simple_shapes(pin: Any, model: Any) -> Any:
    """Spheres at the joints and rods to the child joints: a stand-in when meshes are missing."""
    import coal

    geom = pin.GeometryModel()
    joint_color = np.array([0.85, 0.45, 0.1, 1.0])  # orange joints, grey rods: visible on any background
    rod_color = np.array([0.55, 0.58, 0.62, 1.0])
    for j in range(1, model.njoints):
        pf = _joint_frame(model, j)
        sphere = pin.GeometryObject(f"{model.names[j]}_sphere", j, pf, pin.SE3.Identity(), coal.Sphere(0.004))
        sphere.meshColor = joint_color
        geom.addGeometryObject(sphere)
        for c in range(1, model.njoints):
            if model.parents[c] != j:
                continue
            p = np.array(model.jointPlacements[c].translation)
            L = float(np.linalg.norm(p))
            if L < 1e-9:
                continue
            z = p / L
            x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
            x /= np.linalg.norm(x)
            R = np.column_stack([x, np.cross(z, x), z])
            rod = pin.GeometryObject(f"{model.names[j]}_to_{model.names[c]}", j, pf, pin.SE3(R, 0.5 * p),
                                     coal.Cylinder(0.002, L))
            rod.meshColor = rod_color
            geom.addGeometryObject(rod)
    return geom


def load_mechanism(path: str | Path) -> Mechanism:
    """Load a mechanism from its YAML description (see docs/yaml.md)."""
    import pinocchio as pin

    spec: MechanismSpec = read_spec(path)
    src = spec.source
    fieldname = spec.kind
    mjcf_loops: list[LoopSpec] = []
    visual = None
    if spec.kind == "urdf":
        model = _wrap_parse(src, fieldname, pin.buildModelFromUrdf, str(spec.model_path))
        _check_joint_types(model, src, fieldname)
        try:
            visual = pin.buildGeomFromUrdf(model, str(spec.model_path), pin.GeometryType.VISUAL,
                                           package_dirs=[str(spec.model_path.parent)])
        except Exception as exc:
            warnings.warn(f"{src}: visual geometry of {spec.model_path.name} not loaded ({_first_line(exc)}); "
                          "using simple shapes", MechanismWarning, stacklevel=2)
            visual = _simple_shapes(pin, model)
        q_ref = pin.neutral(model)
    else:
        model, point_cons, frame_cons = _wrap_parse(src, fieldname, pin.buildModelAndConstraintsFromMJCF,
                                                    str(spec.model_path))
        _check_joint_types(model, src, fieldname)
        moved = _fix_mjcf_joint_offsets(pin, model, list(point_cons) + list(frame_cons), spec.model_path)
        if moved:
            warnings.warn(f"{src}: Pinocchio's MJCF parser ignored the joint 'pos' inherited from <default> "
                          f"classes for {moved}; sfplanner re-applied it", MechanismWarning, stacklevel=2)
        for kind, cons in (("position", point_cons), ("pose", frame_cons)):
            for c in cons:
                i = len(mjcf_loops)
                name = c.name or f"{_body_name(model, int(c.joint1_id))}-{_body_name(model, int(c.joint2_id))}"
                fa, fb = f"{name}_anchor1", f"{name}_anchor2"
                for fname, jid, M in ((fa, c.joint1_id, c.joint1_placement), (fb, c.joint2_id, c.joint2_placement)):
                    model.addFrame(pin.Frame(fname, int(jid), _joint_frame(model, int(jid)), pin.SE3(M),
                                             pin.FrameType.OP_FRAME))
                mjcf_loops.append(LoopSpec(name=name, frames=(fa, fb),
                                           constrain=("x", "y", "z") if kind == "position" else COMPONENTS,
                                           field=f"mjcf <equality> #{i} ({name})"))
        try:
            visual = pin.buildGeomFromMJCF(model, str(spec.model_path), pin.GeometryType.VISUAL)
        except Exception as exc:
            warnings.warn(f"{src}: meshes of {spec.model_path.name} not loaded ({_first_line(exc)}); "
                          "drawing simple shapes instead", MechanismWarning, stacklevel=2)
            visual = _simple_shapes(pin, model)
        q_ref = pin.neutral(model)
        if "qpos0" in model.referenceConfigurations:
            q_ref = np.array(model.referenceConfigurations["qpos0"])

    # Loops: YAML entries add loops, or restrict MJCF ones by name.
    by_name = {lp.name: lp for lp in mjcf_loops}
    loops: list[LoopSpec] = list(mjcf_loops)
    for lp in spec.loops:
        if lp.name in by_name:
            if lp.frames is not None:
                raise error(src, f"{lp.field}.name", f"loop {lp.name!r} already comes from the MJCF <equality>",
                            "omit 'frames' to restrict that loop, or choose another name to add a loop")
            allowed = by_name[lp.name].constrain
            extra = [c for c in (lp.constrain or ()) if c not in allowed]
            if extra:
                raise error(src, f"{lp.field}.constrain", f"loop {lp.name!r} only constrains {list(allowed)}; "
                            f"{extra} cannot be added", f"choose a subset of {list(allowed)}")
            loops[loops.index(by_name[lp.name])] = LoopSpec(lp.name, by_name[lp.name].frames, lp.constrain,
                                                            lp.field)
        elif lp.frames is None:
            raise error(src, f"{lp.field}.frames", f"loop {lp.name!r} has no frames and is not an MJCF loop "
                        f"(MJCF loops: {list(by_name)})", "give frames: [frame_a, frame_b] or an MJCF loop name")
        else:
            loops.append(lp)
    restricted = {lp.name for lp in spec.loops}
    auto_drop = [lp.name for lp in mjcf_loops if lp.name not in restricted]

    # Locked joints: Pinocchio's reduced model.
    home: Mapping[str, float] | np.ndarray | None = dict(spec.home) if spec.home else None
    if spec.locked:
        ids = []
        for jn, val in spec.locked.items():
            if not model.existJointName(jn):
                raise error(src, f"locked.{jn}", f"unknown joint {jn!r}; {_closest(jn, list(model.names)[1:])}",
                            "use joint names of the model")
            j = int(model.getJointId(jn))
            jm = model.joints[j]
            if jm.nq == 2:
                q_ref[jm.idx_q:jm.idx_q + 2] = (math.cos(val), math.sin(val))
            else:
                q_ref[jm.idx_q] = val
            ids.append(j)
        keep_q = [k for j in range(1, model.njoints) if j not in ids
                  for k in range(model.joints[j].idx_q, model.joints[j].idx_q + model.joints[j].nq)]
        q_ref_reduced = q_ref[keep_q]
        if visual is not None:
            model, visual = pin.buildReducedModel(model, visual, ids, q_ref)
        else:
            model = pin.buildReducedModel(model, ids, q_ref)
        q_ref = q_ref_reduced
    home_pin = q_ref if spec.kind == "mjcf" and home is None else None
    return Mechanism(model, loops, spec.actuated, source=src, bounds=dict(spec.bounds), visual_model=visual,
                     defaults=spec.defaults, home=home, home_pinocchio=home_pin, mjcf_loops=auto_drop,
                     phi_scale=spec.phi_scale)
