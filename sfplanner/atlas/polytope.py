"""Henderson's polytope: the domain P_i of a chart in its tangent space R^d.

The polytope starts as the box ``[-r, r]^d`` (times :data:`BOX_MARGIN`) that encloses
the ball B_i of radius ``r`` (paper Fig. 5 left) and is cut by one half-space per
neighbouring chart (Fig. 5 right).  Vertices are kept exactly, with the set of faces
each lies on (a bit set), so that a cut is an exact vertex-enumeration update: the
vertices beyond the plane are removed and a new vertex is created on every edge the
plane crosses.  Two vertices span an edge when they share at least ``d - 1`` faces (the
polytope is simple in general position; a vertex lying on the cutting plane is kept
and gains the new face).  The update is a compiled kernel (numba, when installed).

A chart is *open* while some vertex lies outside the ball (``|v| > r``).
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from .._jit import njit

#: Relative tolerance (times r) for "on the plane" and "outside the ball".
REL_TOL = 1e-9
#: Half-side of the initial box, times r: slightly more than the ball's radius, so
#: that in d = 1 the interval's ends lie outside the ball (and the chart is open).
BOX_MARGIN = 1.01

_ONE = np.uint64(1)
#: Spare face rows a new polytope starts with (grown by doubling when the cuts need more).
SPARE_FACES = 8
#: The initial box for each (d, r), copied by new polytopes.
_TEMPLATES: dict = {}


class Polytope:
    """A convex polytope in R^d given by its vertices and their incident faces.

    Faces ``k`` are half-spaces ``normals[k] . u <= offsets[k]``; faces ``0..2d-1``
    are the box faces, later faces are cuts and remember the chart that made them
    (``owners``).  ``masks`` is a (V, W) uint64 array: bit k of a row says the vertex
    lies on face k.  The faces live in arrays with spare rows, filled by the compiled
    cut kernels; ``normals`` (F, d), ``offsets`` (F,) and ``owners`` (F,) are views.
    """

    __slots__ = ("d", "r", "vertices", "masks", "_N", "_o", "_own", "n_faces", "_n2", "max_n2")

    def __init__(self, d: int, r: float) -> None:
        if d < 1:
            raise ValueError("polytope dimension must be >= 1")
        key = (d, float(r))
        tpl = _TEMPLATES.get(key)
        if tpl is not None:
            self.d, self.r = d, float(r)
            self.vertices = tpl.vertices.copy()
            self.masks = tpl.masks.copy()
            self._N, self._o, self._own = tpl._N.copy(), tpl._o.copy(), tpl._own.copy()
            self.n_faces = tpl.n_faces
            self._n2 = tpl._n2.copy()
            self.max_n2 = tpl.max_n2
            return
        self.d = d
        self.r = float(r)
        half = BOX_MARGIN * self.r
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=d)))
        self.vertices = signs * half  # (2^d, d)
        words = (2 * d + 63) // 64
        self.masks = np.zeros((len(signs), words), dtype=np.uint64)
        for v, row in enumerate(signs):
            for k, sgn in enumerate(row):
                face = 2 * k if sgn > 0 else 2 * k + 1
                self.masks[v, face // 64] |= _ONE << np.uint64(face % 64)
        cap = 2 * d + SPARE_FACES
        self._N = np.zeros((cap, d))
        for k in range(d):
            self._N[2 * k, k] = 1.0
            self._N[2 * k + 1, k] = -1.0
        self._o = np.zeros(cap)
        self._o[: 2 * d] = half
        self._own = np.full(cap, -1, dtype=np.int64)
        self.n_faces = 2 * d
        self._n2 = np.einsum("ij,ij->i", self.vertices, self.vertices)
        self.max_n2 = float(self._n2.max())
        if len(_TEMPLATES) < 64:
            tpl = Polytope.__new__(Polytope)
            tpl.d, tpl.r, tpl.max_n2, tpl.n_faces = self.d, self.r, self.max_n2, self.n_faces
            tpl.vertices, tpl.masks, tpl._n2 = self.vertices.copy(), self.masks.copy(), self._n2.copy()
            tpl._N, tpl._o, tpl._own = self._N.copy(), self._o.copy(), self._own.copy()
            _TEMPLATES[key] = tpl

    # -- the faces ---------------------------------------------------------------
    @property
    def normals(self) -> np.ndarray:
        """(F, d) the faces' normals (a view)."""
        return self._N[: self.n_faces]

    @property
    def offsets(self) -> np.ndarray:
        """(F,) the faces' offsets (a view)."""
        return self._o[: self.n_faces]

    @property
    def owners(self) -> np.ndarray:
        """(F,) the chart that made each face (-1 for the box's), a view."""
        return self._own[: self.n_faces]

    def reserve(self, k: int) -> None:
        """Room for k more faces in the face arrays (the kernels write into them)."""
        need = self.n_faces + k
        cap = self._o.shape[0]
        if need <= cap:
            return
        cap = max(2 * cap, need)
        n = self.n_faces
        N = np.zeros((cap, self.d))
        N[:n] = self._N[:n]
        o = np.zeros(cap)
        o[:n] = self._o[:n]
        own = np.full(cap, -1, dtype=np.int64)
        own[:n] = self._own[:n]
        self._N, self._o, self._own = N, o, own

    def adopt(self, V: np.ndarray, M: np.ndarray, n2: np.ndarray, max_n2: float, n_faces: int) -> None:
        """Take the result of a cut kernel that wrote its faces into this polytope's arrays."""
        self.vertices, self.masks, self._n2, self.max_n2, self.n_faces = V, M, n2, max_n2, n_faces

    # -- queries -----------------------------------------------------------------
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    def max_norm2(self) -> float:
        """Largest squared vertex norm (0 when empty)."""
        return self.max_n2

    def outside_vertex(self) -> int:
        """Index of a vertex outside the ball of radius r (the farthest), or -1 if closed."""
        n2 = self._n2
        if n2.size == 0:
            return -1
        k = int(n2.argmax())
        return k if n2[k] > (self.r * (1.0 + REL_TOL)) ** 2 else -1

    def is_open(self) -> bool:
        return self.outside_vertex() >= 0

    def contains(self, u: np.ndarray, tol: float | None = None) -> bool:
        """Whether the point u (d,) satisfies every face (within tol)."""
        tol = REL_TOL * self.r if tol is None else tol
        return bool(np.all(self.normals @ u <= self.offsets + tol))

    # -- the cut -----------------------------------------------------------------
    def cut(self, normal: np.ndarray, offset: float, owner: int = -1) -> bool:
        """Intersect with the half-space ``normal . u <= offset``.

        Returns True when the polytope changed (some vertex was beyond the plane).
        """
        normal = np.ascontiguousarray(normal, dtype=float)
        return self._apply(normal, float(offset), float(np.sqrt(normal @ normal)), owner)

    def _apply(self, normal: np.ndarray, offset: float, norm: float, owner: int) -> bool:
        tol = REL_TOL * self.r * (norm if norm > 1.0 else 1.0)
        if self.n_faces == self._o.shape[0]:
            self.reserve(1)
        changed, V, M, n2, max_n2 = _cut_record(self.vertices, self.masks, normal, offset, tol, self.d - 1,
                                                self._N, self._o, self._own, self.n_faces, owner)
        if not changed:
            return False
        self.vertices, self.masks, self._n2, self.max_n2 = V, M, n2, max_n2
        self.n_faces += 1
        return True

    def cut_by_ball(self, center: np.ndarray, owner: int = -1, radius: float | None = None) -> bool:
        """Cut by the neighbour ball B_j of the given center (its radius, default r).

        The new face is the plane through the intersection of the two spheres (the
        bisector of the centers when the radii are equal): ``2 u.c <= |c|^2 + r^2 - r_j^2``.
        """
        rj = self.r if radius is None else float(radius)
        c = np.ascontiguousarray(center, dtype=float)
        cc = float(c @ c)
        offset = 0.5 * (cc + self.r * self.r - rj * rj)
        # quick rejection: the plane lies at distance offset/|c| from the origin, beyond
        # every vertex when (offset/|c|)^2 exceeds the largest squared vertex norm
        if offset > 0 and offset * offset > self.max_n2 * cc * (1 + 1e-6):
            return False
        return self._apply(c, offset, cc ** 0.5, owner)

    def cut_by_equal_ball(self, center: np.ndarray, cc: float, owner: int) -> bool:
        """:meth:`cut_by_ball` for a ball of radius r whose center (d,) float array has
        squared norm ``cc`` (the bisector plane ``u.c <= cc/2``), for callers that computed
        ``cc`` already."""
        if cc > 4.0 * self.max_n2 * (1 + 1e-6):  # the plane lies beyond every vertex
            return False
        return self._apply(center, 0.5 * cc, math.sqrt(cc), owner)

    def cut_by_equal_balls(self, centers: np.ndarray, cc: np.ndarray, owners,
                           use: np.ndarray | None = None) -> np.ndarray:
        """:meth:`cut_by_equal_ball` for each row of ``centers`` (K, d) in turn (only the rows
        where ``use`` (K,) bool is true, when given), in one compiled call; returns which cuts
        changed the polytope (K,) bool."""
        centers = np.ascontiguousarray(centers, dtype=float)
        K = centers.shape[0]
        cc = np.ascontiguousarray(cc, dtype=float)
        use = np.ones(K, dtype=np.bool_) if use is None else np.ascontiguousarray(use, dtype=np.bool_)
        self.reserve(K)
        changed, V, M, n2, max_n2, nf = _cut_many_kernel(
            self.vertices, self.masks, centers, cc, use, REL_TOL * self.r, self.d - 1,
            self._N, self._o, self._own, self.n_faces, np.asarray(owners, dtype=np.int64))
        self.adopt(V, M, n2, max_n2, nf)
        return changed

    # -- (de)serialisation ---------------------------------------------------------
    def face_lists(self) -> list[list[int]]:
        """For each vertex, the indices of the faces it lies on."""
        bits = np.unpackbits(self.masks.view(np.uint8), axis=1, bitorder="little")[:, : self.n_faces]
        return [np.flatnonzero(row).tolist() for row in bits]

    @classmethod
    def from_data(cls, d, r, vertices, masks, normals, offsets, owners) -> "Polytope":
        """A polytope from its arrays (as :meth:`Atlas.save` writes them): vertices (V, d),
        face bit sets ``masks`` (V, W) uint64, and the faces' normals, offsets and owners."""
        p = cls.__new__(cls)
        p.d = int(d)
        p.r = float(r)
        p.vertices = np.asarray(vertices, dtype=float).reshape(-1, p.d)
        N = np.asarray(normals, dtype=float).reshape(-1, p.d)
        nf = N.shape[0]
        p.n_faces = nf
        cap = nf + SPARE_FACES
        p._N = np.zeros((cap, p.d))
        p._N[:nf] = N
        p._o = np.zeros(cap)
        p._o[:nf] = np.asarray(offsets, dtype=float)
        p._own = np.full(cap, -1, dtype=np.int64)
        p._own[:nf] = np.asarray(owners, dtype=np.int64)
        words = max(1, (nf + 63) // 64)
        m = np.zeros((p.vertices.shape[0], words), dtype=np.uint64)
        given = np.asarray(masks, dtype=np.uint64).reshape(p.vertices.shape[0], -1)
        m[:, : min(words, given.shape[1])] = given[:, :words]
        p.masks = m
        p._n2 = np.einsum("ij,ij->i", p.vertices, p.vertices)
        p.max_n2 = float(p._n2.max()) if p._n2.size else 0.0
        return p


@njit
def _sq_norms(V):
    """Squared norms of the rows of V."""
    n, d = V.shape
    out = np.empty(n)
    for i in range(n):
        acc = 0.0
        for k in range(d):
            acc += V[i, k] * V[i, k]
        out[i] = acc
    return out


@njit
def _popcount(x):
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    # sum the bytes by shifts (no wrapping multiply: also clean as plain Python without numba)
    x = x + (x >> np.uint64(8))
    x = x + (x >> np.uint64(16))
    x = x + (x >> np.uint64(32))
    return int(x & np.uint64(0x7F))


@njit
def _cut_kernel(V, M, normal, offset, word, bit, tol, need):
    """Cut (V, M) by ``normal . u <= offset``: (changed, V', M', squared norms of V').

    V (n, d) vertices, M (n, W) face bit sets.  Vertices beyond the plane (by more than
    tol) go; those on it gain ``bit`` in ``word``; each (inside, outside) pair sharing
    at least ``need`` faces is an edge and yields its intersection with the plane.
    """
    n, d = V.shape
    W = M.shape[1]
    s = np.empty(n)
    n_out = 0
    for i in range(n):
        acc = -offset
        for k in range(d):
            acc += V[i, k] * normal[k]
        s[i] = acc
        if acc > tol:
            n_out += 1
    if n_out == 0:
        return False, V, M, np.empty(0)
    n_in = 0
    for i in range(n):
        if s[i] < -tol:
            n_in += 1
    # room for every kept vertex and every (inside, outside) pair; trimmed below
    cap = n - n_out + n_in * n_out
    V2 = np.empty((cap, d))
    M2 = np.empty((cap, W), dtype=np.uint64)
    t = 0
    for i in range(n):
        if s[i] <= tol:
            for k in range(d):
                V2[t, k] = V[i, k]
            for w in range(W):
                M2[t, w] = M[i, w]
            if s[i] >= -tol:
                M2[t, word] |= bit
            t += 1
    for i in range(n):
        if s[i] < -tol:
            for o in range(n):
                if s[o] > tol:
                    c = 0
                    for w in range(W):
                        c += _popcount(M[i, w] & M[o, w])
                    if c >= need:  # an edge crossing the plane: its intersection point
                        a = s[i] / (s[i] - s[o])
                        for k in range(d):
                            V2[t, k] = V[i, k] + a * (V[o, k] - V[i, k])
                        for w in range(W):
                            M2[t, w] = M[i, w] & M[o, w]
                        M2[t, word] |= bit
                        t += 1
    V2 = V2[:t].copy()
    M2 = M2[:t].copy()
    return True, V2, M2, _sq_norms(V2)


@njit
def _cut_face(V, M, normal, offset, face, tol, need):
    """:func:`_cut_kernel` for a new face number ``face`` (its bit set grown when needed);
    returns (changed, V', M', squared norms, their max)."""
    word = face // 64
    if word >= M.shape[1]:
        M3 = np.zeros((M.shape[0], word + 1), dtype=np.uint64)
        M3[:, : M.shape[1]] = M
        M = M3
    bit = np.uint64(1) << np.uint64(face % 64)
    ch, V2, M2, n2 = _cut_kernel(V, M, normal, offset, word, bit, tol, need)
    if not ch:
        return False, V, M, n2, 0.0
    mx = 0.0
    for i in range(n2.shape[0]):
        if n2[i] > mx:
            mx = n2[i]
    return True, V2, M2, n2, mx


@njit
def _cut_record(V, M, normal, offset, tol, need, FN, Fo, Fown, nf, owner):
    """:func:`_cut_face` as face number nf, recorded in the face arrays (FN, Fo, Fown) when
    the polytope changed (they must have a row nf); returns (changed, V', M', n2', max n2')."""
    ch, V2, M2, n2, mx = _cut_face(V, M, normal, offset, nf, tol, need)
    if ch:
        for k in range(normal.shape[0]):
            FN[nf, k] = normal[k]
        Fo[nf] = offset
        Fown[nf] = owner
    return ch, V2, M2, n2, mx


@njit
def _cut_many_kernel(V, M, N, cc, use, rel_tol, need, FN, Fo, Fown, nf, owners):
    """Cut by the equal balls centered at the rows t of N with ``use[t]`` (squared norms cc),
    in order: the bisector planes ``N[t] . u <= cc[t] / 2`` (see :func:`_cut_kernel`,
    tolerance ``rel_tol max(1, |N[t]|)``), recorded from face nf on with owner ``owners[t]``
    (the face arrays need K spare rows); a plane beyond every vertex is skipped.  Returns
    (changed (K,), V', M', n2', max n2', number of faces)."""
    K = N.shape[0]
    n = V.shape[0]
    changed = np.zeros(K, dtype=np.bool_)
    n2 = _sq_norms(V)
    max_n2 = n2.max() if n > 0 else 0.0
    for t in range(K):
        if not use[t] or cc[t] > 4.0 * max_n2 * (1 + 1e-6):  # unused, or beyond every vertex
            continue
        nrm = np.sqrt(cc[t])
        tol = rel_tol * (nrm if nrm > 1.0 else 1.0)
        ch, V2, M2, n2b, mx = _cut_record(V, M, N[t], 0.5 * cc[t], tol, need, FN, Fo, Fown, nf, owners[t])
        if ch:
            V, M, n2, max_n2 = V2, M2, n2b, mx
            changed[t] = True
            nf += 1
    return changed, V, M, n2, max_n2, nf
