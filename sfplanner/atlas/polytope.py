"""Henderson's polytope: the domain P_i of a chart in its tangent space R^d.

The polytope starts as the box ``[-r, r]^d`` that encloses the ball B_i of radius
``r`` (paper Fig. 5 left) and is cut by one half-space per neighbouring chart (Fig. 5
right).  Vertices are kept exactly, with the set of faces each lies on, so that a cut
is an exact vertex-enumeration update: vertices beyond the plane are removed and a new
vertex is created on every edge that the plane crosses.  Two vertices span an edge when
they share at least ``d - 1`` faces (the polytope is simple in general position; a
vertex lying on the cutting plane is kept and gains the new face).

A chart is *open* while some vertex lies outside the ball (``|v| > r``).
"""
from __future__ import annotations

import itertools

import numpy as np

#: Relative tolerance (times r) for "on the plane" and "outside the ball".
REL_TOL = 1e-9
#: Half-side of the initial box, times r: slightly more than the ball's radius, so
#: that in d = 1 the interval's ends lie outside the ball (and the chart is open).
BOX_MARGIN = 1.01


class Polytope:
    """A convex polytope in R^d given by its vertices and their incident faces.

    Faces ``k`` are half-spaces ``normal_k . u <= offset_k``; faces ``0..2d-1`` are the
    box faces, later faces are cuts and remember the chart that made them (``owner``).
    """

    __slots__ = ("d", "r", "vertices", "masks", "normals", "offsets", "owners")

    def __init__(self, d: int, r: float) -> None:
        if d < 1:
            raise ValueError("polytope dimension must be >= 1")
        self.d = d
        self.r = float(r)
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=d)))
        half = BOX_MARGIN * self.r
        self.vertices = signs * half  # (2^d, d)
        self.masks: list[int] = []
        for row in signs:
            m = 0
            for k, sgn in enumerate(row):
                m |= 1 << (2 * k if sgn > 0 else 2 * k + 1)
            self.masks.append(m)
        eye = np.eye(d)
        self.normals: list[np.ndarray] = []
        for k in range(d):
            self.normals.append(eye[k])
            self.normals.append(-eye[k])
        self.offsets: list[float] = [half] * (2 * d)
        self.owners: list[int] = [-1] * (2 * d)

    # -- queries -----------------------------------------------------------------
    def n_vertices(self) -> int:
        return len(self.masks)

    def outside_vertex(self) -> int:
        """Index of a vertex outside the ball of radius r (the farthest), or -1 if closed."""
        n2 = np.einsum("ij,ij->i", self.vertices, self.vertices)
        k = int(np.argmax(n2))
        return k if n2[k] > (self.r * (1.0 + REL_TOL)) ** 2 else -1

    def is_open(self) -> bool:
        return self.outside_vertex() >= 0

    def contains(self, u: np.ndarray, tol: float | None = None) -> bool:
        """Whether the point u (d,) satisfies every face (within tol)."""
        tol = REL_TOL * self.r if tol is None else tol
        N = np.asarray(self.normals)
        return bool(np.all(N @ u <= np.asarray(self.offsets) + tol))

    # -- the cut -----------------------------------------------------------------
    def cut(self, normal: np.ndarray, offset: float, owner: int = -1) -> bool:
        """Intersect with the half-space ``normal . u <= offset``.

        Returns True when the polytope changed (some vertex was beyond the plane).
        """
        V = self.vertices
        s = V @ normal - offset
        tol = REL_TOL * self.r * max(1.0, float(np.linalg.norm(normal)))
        outside = s > tol
        if not outside.any():
            return False
        face = len(self.offsets)
        bit = 1 << face
        self.normals.append(np.array(normal, dtype=float))
        self.offsets.append(float(offset))
        self.owners.append(int(owner))
        masks = self.masks
        inside_idx = np.nonzero(s < -tol)[0].tolist()
        out_idx = np.nonzero(outside)[0].tolist()
        keep = np.nonzero(~outside)[0].tolist()
        new_v = [V[i] for i in keep]
        new_m = [masks[i] | bit if s[i] >= -tol else masks[i] for i in keep]
        need = self.d - 1
        for i in inside_idx:
            mi = masks[i]
            si = s[i]
            for k in out_idx:
                common = mi & masks[k]
                if common.bit_count() >= need:
                    t = si / (si - s[k])
                    new_v.append(V[i] + t * (V[k] - V[i]))
                    new_m.append(common | bit)
        if new_v:
            self.vertices = np.array(new_v)
        else:  # the whole polytope was cut away (cannot happen for bisector cuts)
            self.vertices = np.zeros((0, self.d))
        self.masks = new_m
        return True

    def cut_by_ball(self, center: np.ndarray, owner: int = -1, radius: float | None = None) -> bool:
        """Cut by the neighbour ball B_j of the given center (its radius, default r).

        The new face is the plane through the intersection of the two spheres (the
        bisector of the centers when the radii are equal): ``2 u.c <= |c|^2 + r^2 - r_j^2``.
        """
        rj = self.r if radius is None else float(radius)
        c = np.asarray(center, dtype=float)
        return self.cut(c, 0.5 * (float(c @ c) + self.r * self.r - rj * rj), owner)

    # -- (de)serialisation ---------------------------------------------------------
    def face_lists(self) -> list[list[int]]:
        """For each vertex, the indices of the faces it lies on."""
        out = []
        for m in self.masks:
            faces = []
            k = 0
            while m:
                if m & 1:
                    faces.append(k)
                m >>= 1
                k += 1
            out.append(faces)
        return out

    @classmethod
    def from_data(cls, d, r, vertices, face_lists, normals, offsets, owners) -> "Polytope":
        p = cls.__new__(cls)
        p.d = int(d)
        p.r = float(r)
        p.vertices = np.asarray(vertices, dtype=float).reshape(-1, p.d)
        p.masks = [sum(1 << int(f) for f in faces) for faces in face_lists]
        p.normals = [np.asarray(n, dtype=float) for n in np.asarray(normals, dtype=float).reshape(-1, p.d)]
        p.offsets = [float(o) for o in offsets]
        p.owners = [int(o) for o in owners]
        return p
