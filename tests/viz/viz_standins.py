"""Small stand-ins for the objects the viz layer draws: a planar five-bar built from a URDF
string with Pinocchio, a PlanResult-like dataclass, and an atlas of the paper's sinusoid.

They follow the contracts of sf.Mechanism / sf.PlanResult / sf.Atlas, and are independent
of the planning engine so that the viz tests stay fast and deterministic.
"""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pinocchio as pin

from sfplanner.path import PlanResult

L = 1.0  # link length
BASE = 1.0  # distance between the two ground pivots


def five_bar_urdf(visuals: bool = False, mesh_file: str | None = None) -> str:
    """Planar five-bar, cut open at the distal joint: two RR chains from the ground.

    Chain 1: a1 (ground, at 0) -> b1 -> frame 'platform' (the closure point).
    Chain 2: a2 (ground, at BASE along x) -> b2 -> frame 'tip2'.
    """

    def link(name, length=L, color="0.8 0.3 0.1 1"):
        if not visuals:
            return f'<link name="{name}"/>'
        geom = f'<cylinder radius="0.04" length="{length}"/>'
        origin = f'<origin xyz="{length / 2} 0 0" rpy="0 1.5707963 0"/>'
        if mesh_file is not None and name == "l2b":
            geom = f'<mesh filename="{mesh_file}" scale="0.3 0.3 0.3"/>'
            origin = f'<origin xyz="{length} 0 0"/>'
        return (f'<link name="{name}"><visual>{origin}<geometry>{geom}</geometry>'
                f'<material name="m_{name}"><color rgba="{color}"/></material></visual></link>')

    def joint(name, parent, child, x):
        return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
                f'<limit lower="-6.3" upper="6.3" effort="1" velocity="1"/></joint>')

    base = '<link name="base"/>' if not visuals else (
        '<link name="base"><visual><origin xyz="0.5 0 -0.03"/><geometry><box size="1.4 0.15 0.04"/>'
        '</geometry><material name="grey"><color rgba="0.4 0.4 0.5 1"/></material></visual></link>')
    return f"""<?xml version="1.0"?>
<robot name="five_bar">
  {base}
  {link("l1a")}{link("l1b", color="0.1 0.5 0.8 1")}{link("l2a")}{link("l2b", color="0.1 0.5 0.8 1")}
  <link name="platform"/><link name="tip2"/>
  {joint("a1", "base", "l1a", 0.0)}
  {joint("b1", "l1a", "l1b", L)}
  {joint("a2", "base", "l2a", BASE)}
  {joint("b2", "l2a", "l2b", L)}
  <joint name="platform_fix" type="fixed"><parent link="l1b"/><child link="platform"/><origin xyz="{L} 0 0"/></joint>
  <joint name="tip2_fix" type="fixed"><parent link="l2b"/><child link="tip2"/><origin xyz="{L} 0 0"/></joint>
</robot>
"""


def write_tetra_stl(path: Path) -> Path:
    """A binary STL tetrahedron (a mesh the exporter must inline)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    with open(path, "wb") as fh:
        fh.write(b"tetra".ljust(80, b" "))
        fh.write(struct.pack("<I", len(faces)))
        for f in faces:
            a, b, c = v[list(f)]
            n = np.cross(b - a, c - a)
            n = n / np.linalg.norm(n)
            fh.write(struct.pack("<12fH", *n, *a, *b, *c, 0))
    return path


class FiveBar:
    """A Pinocchio-backed five-bar with the sf.Mechanism attributes the viz layer uses.

    q = (a1, b1, a2, b2) (all revolute); a1, a2 actuated.  Phi: platform == tip2 (x, y).
    """

    def __init__(self, visuals: bool = False, mesh_file: str | None = None):
        xml = five_bar_urdf(visuals, mesh_file)
        self.pin_model = pin.buildModelFromXML(xml)
        self.visual_model = (
            pin.buildGeomFromUrdfString(self.pin_model, xml, pin.GeometryType.VISUAL) if visuals else None
        )
        self.names = ("a1", "b1", "a2", "b2")
        self.nq = 4
        self.actuated = np.array([0, 2])
        self.unactuated = np.array([1, 3])
        self.lower = np.full(4, -np.pi)
        self.upper = np.full(4, np.pi)
        self._data = self.pin_model.createData()

    def to_pinocchio(self, q):
        return np.asarray(q, dtype=float)  # revolute joints with limits: one coordinate each

    def frame_positions(self, q):
        pin.framesForwardKinematics(self.pin_model, self._data, self.to_pinocchio(q))
        return {f.name: self._data.oMf[i].translation.copy() for i, f in enumerate(self.pin_model.frames)}

    def phi(self, q):
        p = self.frame_positions(q)
        return (p["platform"] - p["tip2"])[:2]

    def jacobian(self, q, h=1e-6):
        q = np.asarray(q, dtype=float)
        J = np.zeros((2, 4))
        for k in range(4):
            e = np.zeros(4)
            e[k] = h
            J[:, k] = (self.phi(q + e) - self.phi(q - e)) / (2 * h)
        return J

    @staticmethod
    def ik(a1: float, a2: float, elbow: float = 1.0):
        """Closed configuration for actuator angles (a1, a2) (None if out of reach)."""
        B1 = L * np.array([np.cos(a1), np.sin(a1)])
        B2 = np.array([BASE, 0.0]) + L * np.array([np.cos(a2), np.sin(a2)])
        d = np.linalg.norm(B2 - B1)
        if d > 2 * L or d < 1e-9:
            return None
        m = 0.5 * (B1 + B2)
        h = np.sqrt(L**2 - (d / 2) ** 2)
        n = np.array([-(B2 - B1)[1], (B2 - B1)[0]]) / d
        P = m + elbow * h * n
        b1 = np.arctan2(*(P - B1)[::-1]) - a1
        b2 = np.arctan2(*(P - B2)[::-1]) - a2
        return np.array([a1, b1, a2, b2])


def FakeResult(status, path, b, length, n_charts, seconds, message, names, atlas=None):
    """A hand-made result: the real PlanResult filled with a stand-in path."""
    return PlanResult(status=status, path=path, b=b, length=length, n_charts=n_charts, seconds=seconds,
                      message=message, names=tuple(names), atlas=atlas)


def five_bar_result(n: int = 60) -> PlanResult:
    t = np.linspace(0.0, 1.0, n)
    a1 = 1.9 - 0.9 * t
    a2 = 1.3 - 0.9 * t
    path = np.array([FiveBar.ik(x, y) for x, y in zip(a1, a2)])
    assert not any(p is None for p in path)
    path = np.asarray(path, dtype=float)
    mech = FiveBar()
    b = np.array([1.0 / np.linalg.det(mech.jacobian(q)[:, mech.unactuated]) for q in path])
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    return FakeResult("found", path, b, length, 0, 0.0, "stand-in", mech.names)


# ---- the paper's sinusoid (Sec. IV-A), with paper's q1,q2,q3 named q0,q1,q2 -------------
SIGMA, OMEGA = 0.5, 0.25


def sinusoid_phi(q):
    return np.array([q[0] - SIGMA * np.cos(OMEGA * (q[1] ** 2 + q[2] ** 2))])


def sinusoid_jac(q):
    s = OMEGA * (q[1] ** 2 + q[2] ** 2)
    k = 2 * SIGMA * OMEGA * np.sin(s)
    return np.array([[1.0, k * q[1], k * q[2]]])


def standin_sinusoid():
    import sfplanner as sf

    return sf.ImplicitMechanism(sinusoid_phi, [0, 1], [-1, -6, -6], [1, 6, 6], jacobian=sinusoid_jac)


def sinusoid_det(q):
    return sinusoid_jac(q)[0, 2]  # det(Phi_y), y = q2


class SinusoidAtlas:
    """Charts of M (x = (q0, q1, q2, b)) on a hexagonal grid of (q1, q2): center, tangent
    basis (null space of F_x), a hexagon of radius r as the polytope; |b| > bmax is out of D."""

    def __init__(self, r: float = 0.5, extent: float = 5.0, bmax: float = 12.0, open_ring: float = 4.5):
        pts = []
        dy = r * np.sqrt(3) / 2
        for i, y in enumerate(np.arange(-extent, extent + 1e-9, dy)):
            for x in np.arange(-extent + (i % 2) * r / 2, extent + 1e-9, r):
                q = np.array([SIGMA * np.cos(OMEGA * (x * x + y * y)), x, y])
                d = sinusoid_det(q)
                if abs(d) < 1e-3:
                    continue
                pts.append(np.append(q, 1.0 / d))
        self.centers = np.array(pts)
        self.coordinate_names = ("q0", "q1", "q2", "b")
        self.in_domain = np.abs(self.centers[:, 3]) <= bmax
        self.is_open = np.hypot(self.centers[:, 1], self.centers[:, 2]) > open_ring
        self._r = r
        self._bases = [self._basis(x) for x in self.centers]
        from scipy.spatial import cKDTree

        self._tree = cKDTree(self.centers[:, 1:3])

    @staticmethod
    def _basis(x):
        # F = [Phi(q); det(q) b - 1]; F_x by central differences.
        def F(z):
            return np.array([sinusoid_phi(z[:3])[0], sinusoid_det(z[:3]) * z[3] - 1.0])

        h = 1e-6
        J = np.array([(F(x + h * e) - F(x - h * e)) / (2 * h) for e in np.eye(4)]).T
        _, _, Vt = np.linalg.svd(J)
        return Vt[2:].T  # (4, 2)

    def basis(self, i):
        return self._bases[i]

    def polytope_vertices(self, i):
        a = np.linspace(0, 2 * np.pi, 7)[:-1] + 0.3
        R = self._r / np.sqrt(3) * 1.15
        return np.stack([R * np.cos(a), R * np.sin(a)], axis=1)

    def neighbors(self, i):
        idx = self._tree.query_ball_point(self.centers[i, 1:3], 1.1 * self._r)
        return np.array([j for j in idx if j != i], dtype=int)


def standin_sinusoid_result(atlas: SinusoidAtlas | None = None, n: int = 80) -> PlanResult:
    """A singularity-free path from (4.33, -0.38) to (-4.33, -0.38) (q1, q2) on the surface."""
    rad = np.hypot(4.33, 0.38)  # stays in the annulus between the singular circles, q2 < 0
    ang0 = np.arctan2(-0.38, 4.33)
    ang = np.linspace(ang0, -np.pi - ang0, n)
    q1 = rad * np.cos(ang)
    q2 = rad * np.sin(ang)
    q0 = SIGMA * np.cos(OMEGA * (q1**2 + q2**2))
    path = np.stack([q0, q1, q2], axis=1)
    b = np.array([1.0 / sinusoid_det(q) for q in path])
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    return FakeResult("found", path, b, length, 0 if atlas is None else len(atlas.centers), 0.0,
                      "stand-in", ("q0", "q1", "q2"), atlas)
