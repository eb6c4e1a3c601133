"""The closed-chain :class:`Mechanism`: a Pinocchio model, its joints and its loops, evaluated.

Built by :func:`~sfplanner.mechanism.loader.load_mechanism` from a URDF or MJCF tree plus a
YAML file (:mod:`.spec`).  It provides the interface the planning engine consumes (the same as
:class:`~sfplanner.mechanism.implicit.ImplicitMechanism`):

* ``q`` holds one coordinate per joint, in Pinocchio's velocity order (``names``); a continuous
  joint is one angle here and ``(cos, sin)`` in Pinocchio (:meth:`Mechanism.to_pinocchio`);
  see :mod:`.joints`.
* ``Phi`` stacks, for every loop, the selected components of the translation difference
  ``p_a - p_b`` of its two frames (world axes) and of ``log3(R_a^T R_b)`` (rotation); see
  :mod:`.loops`.
* ``Phi_q`` comes from frame Jacobians (``LOCAL_WORLD_ALIGNED``); the second derivatives
  from Pinocchio's kinematic Hessians (translation) plus the exact derivative of ``Jlog3``
  (rotation, :mod:`.so3`).  All are exact everywhere, not only at closure.

The checks made when the mechanism is built (redundant and dependent rows, mobility, home)
use :mod:`.assembly`.
"""
from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import MechanismError
from . import assembly
from .joints import INFINITE_LIMIT, PERIODIC_SPAN, TWO_PI, JointLayout  # noqa: F401  (re-exported)
from .loops import Loop, LoopSet, resolve_loops
from .so3 import _jlog3_coeffs, jlog3, jlog3_derivative  # noqa: F401  (re-exported)
from .spec import LoopSpec, closest, error

log = logging.getLogger("sfplanner.mechanism")

ZERO_ROW_TOL = assembly.ZERO_ROW_TOL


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

        self._joints = JointLayout.from_model(model, self.source, bounds)
        self.nq = self._joints.nq
        self.names: tuple[str, ...] = self._joints.names
        self.joint_kinds: tuple[str, ...] = self._joints.kinds
        self.lower = self._joints.lower
        self.upper = self._joints.upper
        self.periodic = self._joints.periodic
        self._set_loops(LoopSet(resolve_loops(model, loops, self.source, mjcf_loops)))
        self._check_rows(seed)
        self._set_actuation(actuated)
        self.home: np.ndarray | None = None
        if home_pinocchio is not None:
            home = self.from_pinocchio(home_pinocchio)
        if home is not None and len(home):
            self.home = self._assemble_home(home)

    # -- setup steps -------------------------------------------------------------------------------
    def _set_loops(self, loopset: LoopSet) -> None:
        self._loopset = loopset
        self.loops_resolved: tuple[Loop, ...] = loopset.loops
        self.loops: tuple[str, ...] = loopset.names
        self._row_info = loopset.row_info
        self.rows: tuple[str, ...] = loopset.rows
        self._frame_ids = loopset.frame_ids

    def _check_rows(self, seed: int) -> None:
        """Redundant (identically zero) rows, dependent rows and the mobility, at random samples of D."""
        src = self.source
        rng = np.random.default_rng(seed)
        samples = [self._random_q(rng) for _ in range(4)]
        vals = np.array([self.evaluate(q, 1)[0] for q in samples])
        jacs = np.array([self.evaluate(q, 1)[1] for q in samples])
        drop = assembly.identically_zero_rows(vals, jacs, self._row_info, self.loops_resolved, src)
        self.redundant_rows: tuple[str, ...] = ()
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
            self._set_loops(self._loopset.without(drop))
            jacs = np.array([self.evaluate(q, 1)[1] for q in samples])
        self.ne = len(self._row_info)
        if self.ne >= self.nq:
            raise MechanismError(f"{src}: field 'loops': {self.ne} loop equations for {self.nq} joints leave no "
                                 "mobility. Fix: constrain fewer components (e.g. [x, y] for planar loops)")
        ranks = [assembly.numerical_rank(J) for J in jacs]
        if max(ranks) < self.ne:
            dep = assembly.dependent_rows(jacs[int(np.argmax(ranks))], max(ranks))
            lp = self.loops_resolved[self._row_info[dep[0]][0]]
            raise error(src, f"{lp.field}.constrain",
                        f"the loop equations are dependent: Phi_q has rank {max(ranks)} < {self.ne} at every "
                        f"sampled configuration; rows {[self.rows[i] for i in dep]} are combinations of the others",
                        f"remove component(s) {[self._row_info[i][1] for i in dep]} from the constrain list "
                        f"of loop {lp.name!r}")
        self.mobility = self.nq - self.ne

    def _set_actuation(self, actuated: Sequence[str]) -> None:
        src, d = self.source, self.mobility
        act = []
        for a in actuated:
            if a not in self.names:
                raise error(src, "actuated", f"unknown joint {a!r}; {closest(a, self.names)}",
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

    def _assemble_home(self, home: Mapping[str, float] | np.ndarray) -> np.ndarray:
        src = self.source
        if isinstance(home, Mapping):
            q0 = self._default_guess()
            for k, v in home.items():
                if k not in self.names:
                    raise error(src, f"home.{k}", f"unknown joint {k!r}; {closest(k, self.names)}",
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
        r = assembly.numerical_rank(J)
        if r < self.ne:
            dep = assembly.dependent_rows(J, r)
            raise error(src, "home", f"Phi_q is rank deficient ({r} < {self.ne}) at the home configuration; "
                        f"rows {[self.rows[i] for i in dep]} are dependent there",
                        "move home away from this C-space singularity, or drop those components from "
                        "constrain")
        return qh

    def _random_q(self, rng: np.random.Generator) -> np.ndarray:
        return assembly.random_q(self.lower, self.upper, rng)

    def _default_guess(self) -> np.ndarray:
        return assembly.default_guess(self.lower, self.upper, self.periodic)

    def _dependent_rows(self, J: np.ndarray, rank: int) -> list[int]:
        return assembly.dependent_rows(J, rank)

    # -- coordinates -------------------------------------------------------------------------------
    def to_pinocchio(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (``pin_model.nq``) of ``q``: continuous joints as (cos, sin)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise MechanismError(f"{self.source}: q must have shape ({self.nq},), got {q.shape}")
        return self._joints.to_pinocchio(q)

    def from_pinocchio(self, qp: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_pinocchio` (continuous angles in (-pi, pi])."""
        qp = np.asarray(qp, dtype=float)
        if qp.shape != (self._joints.pin_nq,):
            raise MechanismError(f"{self.source}: Pinocchio q must have shape ({self._joints.pin_nq},), "
                                 f"got {qp.shape}")
        return self._joints.from_pinocchio(qp)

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
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        nv = self.nq

        def frame_jacobians() -> np.ndarray:
            return np.array([pin.getFrameJacobian(m, d, f, LWA) for f in fids])  # (nf, 6, nv)

        def frame_hessians() -> np.ndarray:
            # Pinocchio 4.1.0 hands back Eigen's column-major (6, nv, nv) buffer seen with C strides:
            # its C-order memory is the F-order tensor, i.e. the C-order (nv, nv, 6) one.
            # Hraw[f, k, j, a] = dJ_f[a, j]/dq_k.
            return np.array([pin.getFrameKinematicHessian(m, d, f, LWA) for f in fids]).reshape(len(fids), nv, nv, 6)

        return self._loopset.evaluate(pin, placements, frame_jacobians, frame_hessians, order, self.phi_scale)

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
                raise MechanismError(f"{self.source}: {what}: unknown joint {key!r}; {closest(str(key), self.names)}."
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
        if held.all():
            raise MechanismError(f"{self.source}: complete(): every coordinate is fixed; nothing to solve")
        q, res, ok = assembly.newton(self.evaluate, q, held, tol=tol, max_iter=max_iter)
        if ok:
            return q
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


def __getattr__(name: str) -> Any:
    """``load_mechanism`` and ``MechanismWarning`` moved to :mod:`.loader`; still importable from here."""
    if name in ("load_mechanism", "MechanismWarning"):
        from . import loader

        return getattr(loader, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
