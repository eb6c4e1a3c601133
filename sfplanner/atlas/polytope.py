"""Henderson's polytope: the domain P_i of a chart in its tangent space R^d.

The polytope starts as the box ``[-r, r]^d`` (times :data:`BOX_MARGIN`) that encloses
the ball B_i of radius ``r`` (paper Fig. 5 left) and is cut by one half-space per
neighbouring chart (Fig. 5 right).  Vertices are kept exactly, with the set of faces
each lies on (a bit set), so that a cut is an exact vertex-enumeration update: the
vertices beyond the plane are removed and a new vertex is created on every edge the
plane crosses.  Two vertices span an edge when they share at least ``d - 1`` faces (the
polytope is simple in general position; a vertex lying on the cutting plane is kept
and gains the new face) and, when one of them lies on more than d faces (degenerate), no
third vertex lies on all the faces they share (the combinatorial adjacency test).  The
update is a compiled kernel (numba, when installed).

All the polytopes of an atlas live in one :class:`PolytopeStore` (one array of vertices,
one of face bit sets, one of faces, each polytope a block of rows), so that the
coordination of a new chart with all its neighbours, every cut of every polytope
involved, is one compiled call (:func:`sfplanner.atlas.atlas._coordinate`).  :class:`Polytope`
is a view of one block (a standalone ``Polytope(d, r)`` has a store of its own).

The kernels take the store's arrays grouped as one :class:`StoreArrays` (a NamedTuple: numba
compiles it as a tuple of arrays) and the initial box as one :class:`Box`.  They are this
module's public kernels, for the atlas's coordination kernel to call: :func:`add_box`,
:func:`cut_store`, :func:`equal_ball_cut` (and :func:`outside_direction`).  Each returns a status
(:class:`sfplanner.codes.Cut`): UNCHANGED, CHANGED, or the room it needs (NEED_V, NEED_F, NEED_W;
nothing was changed: :meth:`PolytopeStore.grow` makes it and the call is repeated; a kernel asking for
rows writes how many into ``tops[2]`` / ``tops[3]``).

Rows a polytope gives up (its block moved to a bigger one, or its vertices dropped) are dead until
the store next runs out of rows: :meth:`PolytopeStore.grow` then *compacts* the arrays (:data:`RECLAIM`),
copying only the live blocks, in polytope order, into new arrays twice the size of the rows they hold
plus the rows asked for, so that the store's size tracks the live rows (not every row ever handed out).
The copies are exact, so the polytopes, hence the atlas, are the same bit for bit; views read before
stay valid (the old arrays are left untouched, as after a plain growth).

A cut finds the edges its plane crosses by hashing edge keys (:func:`_crossing_edges`): the pairs,
in the order, of the test of every (inside, outside) vertex pair, at O(d) per vertex.

A polytope of the store may be *lazy* (atlases of d >= ``sfplanner.atlas.atlas.LAZY_FROM_D``): its
face block holds the box's faces and the cuts recorded since (:func:`push_cut`), it has no vertex
rows, and its vertices are computed when first asked for (:meth:`PolytopeStore.materialize`: every
reading and cut of a :class:`Polytope` view does it first).  A closed polytope can be released
(:meth:`PolytopeStore.release`): lazy again, known closed for good.

A chart is *open* while some vertex lies outside the ball (``|v| > r``).
"""
from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np

from .._jit import njit
from ..codes import Cut

#: Relative tolerance (times r) for "on the plane" and "outside the ball".
REL_TOL = 1e-9
#: Vertices whose squared norms agree to this relative tolerance are tied for the expansion
#: (:func:`outside_direction`): the first of them is taken.
TIE_RTOL = 1e-10
#: Half-side of the initial box, times r: slightly more than the ball's radius, so
#: that in d = 1 the interval's ends lie outside the ball (and the chart is open).
BOX_MARGIN = 1.01
#: Spare face rows a new polytope starts with (its block moves, doubled, when full).
SPARE_FACES = 8
#: Whether a store that runs out of rows compacts (drops the dead rows: blocks that moved, vertices of
#: released polytopes) into arrays sized by the live rows; False: the arrays only double, keeping every
#: row ever handed out (the layout before compaction; for comparisons).
RECLAIM = True

# The store kernels' status ints (sfplanner.codes.Cut; module-level ints: numba constants).
UNCHANGED, CHANGED = int(Cut.UNCHANGED), int(Cut.CHANGED)
NEED_V, NEED_F, NEED_W = int(Cut.NEED_V), int(Cut.NEED_F), int(Cut.NEED_W)


class StoreArrays(NamedTuple):
    """The arrays of a :class:`PolytopeStore`, as its kernels take them (one argument).

    Rows ``vs[p] .. vs[p] + vn[p] - 1`` of ``V``, ``M``, ``N2`` are polytope p's vertices (room
    for ``vc[p]`` rows), rows ``fs[p] .. fs[p] + fn[p] - 1`` of ``FN``, ``Fo``, ``Fown`` its faces
    (room for ``fc[p]``).  The kernels write into the arrays (never replace them); the store
    re-packs the tuple when it reallocates one (growth).
    """

    V: np.ndarray  #: (capV, d) vertices
    M: np.ndarray  #: (capV, W) uint64 face bit sets: bit k says the vertex lies on face k
    N2: np.ndarray  #: (capV,) squared vertex norms
    vs: np.ndarray  #: (capP,) int64 first vertex row of each polytope
    vn: np.ndarray  #: (capP,) int64 number of vertices
    vc: np.ndarray  #: (capP,) int64 vertex rows reserved
    maxn2: np.ndarray  #: (capP,) largest squared vertex norm (0 when empty)
    FN: np.ndarray  #: (capF, d) face normals
    Fo: np.ndarray  #: (capF,) face offsets: ``FN[f] . u <= Fo[f]``
    Fown: np.ndarray  #: (capF,) int64 the chart that made the face (-1: the box)
    fs: np.ndarray  #: (capP,) int64 first face row of each polytope
    fn: np.ndarray  #: (capP,) int64 number of faces
    fc: np.ndarray  #: (capP,) int64 face rows reserved
    tops: np.ndarray  #: (4,) int64 first free row of V and of FN; rows asked for by the last NEED_V, NEED_F
    lazy: np.ndarray  #: (capP,) int8: 0 has its vertices; no vertices (pending half-spaces): 1 open or not known, 2 known closed


class Box(NamedTuple):
    """The initial polytope ``[-half, half]^d``, as :func:`add_box` writes it."""

    V: np.ndarray  #: (2^d, d) vertices
    M: np.ndarray  #: (2^d, W) uint64 face bit sets (faces 2k: +u_k, 2k+1: -u_k)
    N: np.ndarray  #: (2d, d) face normals
    half: float  #: every face's offset (BOX_MARGIN r)
    spare: int  #: face rows reserved beyond the box's (SPARE_FACES)


class PolytopeStore:
    """The polytopes of one atlas (dimension d, radius r) in shared arrays (:attr:`arrays`).

    Rows ``vs[p] .. vs[p] + vn[p] - 1`` of ``V`` (vertices, (capV, d)), ``M`` (face bit
    sets, (capV, W) uint64: bit k says the vertex lies on the polytope's face k) and
    ``N2`` (squared norms) are polytope p's; its faces are rows ``fs[p] .. fs[p] +
    fn[p] - 1`` of ``FN`` (normals), ``Fo`` (offsets) and ``Fown`` (the chart that made
    the face, -1 for the box's).  A block that outgrows its capacity moves to the end of
    the arrays with twice the room; when the arrays are full they are compacted into new ones
    (:meth:`grow`, the live blocks only; with :data:`RECLAIM` off they double), and :attr:`arrays`
    is re-packed: hold on to the tuple only while nothing grows.
    """

    def __init__(self, d: int, r: float, capacity: int = 64) -> None:
        if d < 1:
            raise ValueError("polytope dimension must be >= 1")
        self.d, self.r = int(d), float(r)
        half = BOX_MARGIN * self.r
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=self.d)))
        box_V = signs * half  # (2^d, d)
        words = (2 * self.d + 63) // 64
        box_M = np.zeros((len(signs), words), dtype=np.uint64)
        for v, row in enumerate(signs):
            for k, sgn in enumerate(row):
                face = 2 * k if sgn > 0 else 2 * k + 1
                box_M[v, face // 64] |= np.uint64(1) << np.uint64(face % 64)
        box_N = np.zeros((2 * self.d, self.d))
        for k in range(self.d):
            box_N[2 * k, k] = 1.0
            box_N[2 * k + 1, k] = -1.0
        #: The initial box as :func:`add_box` takes it.
        self.box = Box(box_V, box_M, box_N, half, SPARE_FACES)
        nbox = len(signs)
        cap = max(1, int(capacity))
        nv, nf = cap * 2 * nbox, cap * (2 * self.d + SPARE_FACES)
        #: The fewest vertex and face rows compacted arrays have (the initial ones').
        self.min_rows = (nv, nf)
        ints = [np.zeros(cap, dtype=np.int64) for _ in range(6)]
        #: The arrays, grouped as the kernels take them (re-packed when one is reallocated).
        self.arrays = StoreArrays(
            V=np.zeros((nv, self.d)), M=np.zeros((nv, words), dtype=np.uint64), N2=np.zeros(nv),
            vs=ints[0], vn=ints[1], vc=ints[2], maxn2=np.zeros(cap),
            FN=np.zeros((nf, self.d)), Fo=np.zeros(nf), Fown=np.full(nf, -1, dtype=np.int64),
            fs=ints[3], fn=ints[4], fc=ints[5], tops=np.zeros(4, dtype=np.int64),
            lazy=np.zeros(cap, dtype=np.int8))
        self.count = 0

    # -- growth ------------------------------------------------------------------
    def _reserve_rows(self, need_v: int = 0, need_f: int = 0) -> None:
        """Room for need_v more vertex rows and need_f more face rows after the tops."""
        a = self.arrays
        if a.tops[0] + need_v > a.V.shape[0]:
            cap = max(2 * a.V.shape[0], int(a.tops[0] + need_v))
            a = a._replace(V=_grown(a.V, cap), M=_grown(a.M, cap), N2=_grown(a.N2, cap))
        if a.tops[1] + need_f > a.Fo.shape[0]:
            cap = max(2 * a.Fo.shape[0], int(a.tops[1] + need_f))
            a = a._replace(FN=_grown(a.FN, cap), Fo=_grown(a.Fo, cap), Fown=_grown(a.Fown, cap, fill=-1))
        self.arrays = a

    def _more_words(self) -> None:
        old = self.arrays.M
        M = np.zeros((old.shape[0], old.shape[1] + 1), dtype=np.uint64)
        M[:, : old.shape[1]] = old
        self.arrays = self.arrays._replace(M=M)

    def grow(self, code: int) -> None:
        """Make the room a kernel asked for (its status code: NEED_V, NEED_F or NEED_W; the rows it
        needs in ``tops[2]``, ``tops[3]``): the vertex or face arrays compacted (:meth:`compact`), or
        doubled when :data:`RECLAIM` is off."""
        a = self.arrays
        if code == NEED_V:
            if RECLAIM:
                self.compact(vertex_rows=int(a.tops[2]))
            else:
                self._reserve_rows(need_v=a.V.shape[0])
        elif code == NEED_F:
            if RECLAIM:
                self.compact(face_rows=int(a.tops[3]))
            else:
                self._reserve_rows(need_f=a.Fo.shape[0])
        elif code == NEED_W:
            self._more_words()

    def compact(self, vertex_rows: int | None = None, face_rows: int | None = None) -> None:
        """New vertex arrays (when ``vertex_rows`` is given) and/or face arrays (``face_rows``) holding
        only the live blocks: each polytope that has vertices keeps its ``vc`` rows (its ``vn``
        vertices copied), each polytope its ``fc`` face rows (its ``fn`` faces copied), packed in
        polytope order from row 0; the arrays get ``2 (held + asked)`` rows (at least
        :attr:`min_rows`), so that ``asked`` more rows fit at the top and the next compaction comes
        after at least as many rows as it copied.  Exact copies: the polytopes are unchanged; the old
        arrays are not written (views of them stay valid)."""
        S = self.arrays
        n = self.count
        if vertex_rows is not None:
            live = np.flatnonzero((S.lazy[:n] == 0) & (S.vc[:n] > 0))
            starts, src, dst, held = _packing(S.vs[live], S.vn[live], S.vc[live])
            cap = max(self.min_rows[0], 2 * (held + max(int(vertex_rows), 0)))
            V, M, N2 = (np.zeros((cap,) + x.shape[1:], dtype=x.dtype) for x in (S.V, S.M, S.N2))
            V[dst], M[dst], N2[dst] = S.V[src], S.M[src], S.N2[src]
            S.vs[live] = starts
            S.tops[0] = held
            S = S._replace(V=V, M=M, N2=N2)
        if face_rows is not None:
            live = np.flatnonzero(S.fc[:n] > 0)
            starts, src, dst, held = _packing(S.fs[live], S.fn[live], S.fc[live])
            cap = max(self.min_rows[1], 2 * (held + max(int(face_rows), 0)))
            FN, Fo = np.zeros((cap, self.d)), np.zeros(cap)
            Fown = np.full(cap, -1, dtype=np.int64)
            FN[dst], Fo[dst], Fown[dst] = S.FN[src], S.Fo[src], S.Fown[src]
            S.fs[live] = starts
            S.tops[1] = held
            S = S._replace(FN=FN, Fo=Fo, Fown=Fown)
        self.arrays = S

    def usage(self) -> dict[str, int]:
        """Rows of the vertex arrays: ``allocated`` (their length), ``top`` (the first row never handed
        out since the last compaction: dead rows included), ``reserved`` and ``live`` (the capacity
        and the vertex count of the polytopes that have vertices); the same for the face rows
        (``f_*``: every polytope has faces)."""
        S = self.arrays
        n = self.count
        has = S.lazy[:n] == 0
        return {"allocated": int(S.V.shape[0]), "top": int(S.tops[0]), "reserved": int(S.vc[:n][has].sum()),
                "live": int(S.vn[:n][has].sum()), "f_allocated": int(S.Fo.shape[0]), "f_top": int(S.tops[1]),
                "f_reserved": int(S.fc[:n].sum()), "f_live": int(S.fn[:n].sum())}

    def slot(self) -> int:
        """A new polytope's index, its block not yet written (a kernel writes :attr:`box` there
        with :func:`add_box`; :meth:`new` does both)."""
        p = self.count
        a = self.arrays
        if p == a.vs.shape[0]:
            cap = 2 * p
            self.arrays = a._replace(**{name: _grown(getattr(a, name), cap)
                                        for name in ("vs", "vn", "vc", "fs", "fn", "fc", "maxn2", "lazy")})
        self.count += 1
        return p

    def new(self) -> int:
        """A new polytope, the initial box; returns its index."""
        p = self.slot()
        while True:
            code = add_box(self.arrays, p, self.box)
            if code == CHANGED:
                return p
            self.grow(code)

    def add(self, vertices, masks, normals, offsets, owners) -> int:
        """A polytope from its arrays: vertices (n, d), face bit sets (n, w) uint64, and its
        faces' normals (F, d), offsets (F,) and owners (F,); returns its index."""
        vertices = np.asarray(vertices, dtype=float).reshape(-1, self.d)
        normals = np.asarray(normals, dtype=float).reshape(-1, self.d)
        n, nf = vertices.shape[0], normals.shape[0]
        masks = np.asarray(masks, dtype=np.uint64).reshape(n, -1)
        while self.arrays.M.shape[1] * 64 < max(nf, 1):
            self._more_words()
        vcap, fcap = max(2 * n, 2 ** self.d), nf + SPARE_FACES
        self._reserve_rows(vcap, fcap)
        p = self.slot()
        S = self.arrays
        a, b = int(S.tops[0]), int(S.tops[1])
        S.V[a:a + n] = vertices
        S.M[a:a + n] = 0
        w = min(masks.shape[1], S.M.shape[1])
        S.M[a:a + n, :w] = masks[:, :w]
        n2 = np.einsum("ij,ij->i", vertices, vertices)
        S.N2[a:a + n] = n2
        S.FN[b:b + nf] = normals
        S.Fo[b:b + nf] = np.asarray(offsets, dtype=float).reshape(-1)
        S.Fown[b:b + nf] = np.asarray(owners, dtype=np.int64).reshape(-1)
        S.vs[p], S.vn[p], S.vc[p] = a, n, vcap
        S.fs[p], S.fn[p], S.fc[p] = b, nf, fcap
        S.lazy[p] = 0
        S.maxn2[p] = float(n2.max()) if n else 0.0
        S.tops[0] += vcap
        S.tops[1] += fcap
        return p

    # -- cuts ----------------------------------------------------------------------
    def cut(self, p: int, normal: np.ndarray, offset: float, owner: int, tol: float) -> bool:
        """Cut polytope p by ``normal . u <= offset`` (vertices within tol of the plane are on it)."""
        self.materialize(p)
        while True:
            code = cut_store(self.arrays, p, normal, offset, owner, tol, self.d - 1)
            if code <= CHANGED:
                return code == CHANGED
            self.grow(code)

    # -- lazy polytopes --------------------------------------------------------------
    def is_lazy(self, p: int) -> bool:
        """Whether polytope p has no vertices yet (its faces are the box's and pending half-spaces)."""
        return bool(self.arrays.lazy[p])

    def is_known_closed(self, p: int) -> bool:
        """Whether p is a lazy polytope released closed (:meth:`release`): it has no vertex outside
        the ball, and no later cut can give it one."""
        return int(self.arrays.lazy[p]) == 2

    def release(self, p: int) -> None:
        """Drop the vertices of a closed polytope p (no vertex outside the ball): it becomes lazy again,
        known closed; its faces stay, later cuts are recorded (:func:`push_cut`: one that lies beyond
        its last largest vertex norm is skipped), and its vertices are recomputed if ever asked for."""
        S = self.arrays
        if S.lazy[p]:
            return
        if S.maxn2[p] > (self.r * (1.0 + REL_TOL)) ** 2:
            raise ValueError(f"polytope {p} is open: only a closed polytope can be released")
        S.lazy[p] = 2
        S.vn[p] = 0
        S.vc[p] = 0

    def materialize(self, p: int) -> None:
        """Give a lazy polytope p its vertices: the box cut by its pending half-spaces
        (:func:`replay_cuts`), nearest planes first (fewer vertices on the way, and the farther
        planes are then often skipped at once); a no-op for a polytope that has them.  The polytope
        is the intersection of the same half-spaces as eager cuts in arrival order would give (the
        same vertices, up to the cut tolerance, in another order; possibly other redundant faces)."""
        S = self.arrays
        if not S.lazy[p]:
            return
        b, n = int(S.fs[p]) + 2 * self.d, int(S.fn[p]) - 2 * self.d
        order = np.argsort(S.Fo[b:b + n], kind="stable")
        PN, Po, Pown = S.FN[b:b + n][order], S.Fo[b:b + n][order], S.Fown[b:b + n][order]
        state = np.array([-1], dtype=np.int64)
        while True:
            code = replay_cuts(self.arrays, p, self.box, PN, Po, Pown, REL_TOL * self.r, self.d - 1, state)
            if code <= CHANGED:
                return
            self.grow(code)

    # -- reading ---------------------------------------------------------------------
    def vertices(self, p: int) -> np.ndarray:
        """(n, d) polytope p's vertices (a view)."""
        self.materialize(p)
        S = self.arrays
        a = S.vs[p]
        return S.V[a:a + S.vn[p]]

    def masks(self, p: int) -> np.ndarray:
        """(n, W) uint64 polytope p's face bit sets (a view)."""
        self.materialize(p)
        S = self.arrays
        a = S.vs[p]
        return S.M[a:a + S.vn[p]]

    def faces(self, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Polytope p's faces: normals (F, d), offsets (F,), owners (F,) (views)."""
        self.materialize(p)
        S = self.arrays
        b, n = S.fs[p], S.fn[p]
        return S.FN[b:b + n], S.Fo[b:b + n], S.Fown[b:b + n]


def _packing(starts: np.ndarray, used: np.ndarray, room: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Blocks (first rows ``starts``, ``used`` rows in use of ``room``) packed one after the other
    from row 0: their new first rows, the rows to copy (old, new: the used ones) and the rows held
    (the sum of ``room``)."""
    room = room.astype(np.int64)
    used = used.astype(np.int64)
    new = np.zeros(room.shape[0], dtype=np.int64)
    np.cumsum(room[:-1], out=new[1:])
    within = np.arange(int(used.sum()), dtype=np.int64) - np.repeat(np.cumsum(used) - used, used)
    return new, np.repeat(starts.astype(np.int64), used) + within, np.repeat(new, used) + within, int(room.sum())


def _grown(a: np.ndarray, rows: int, fill=0) -> np.ndarray:
    out = np.full((rows,) + a.shape[1:], fill, dtype=a.dtype)
    out[: a.shape[0]] = a
    return out


class Polytope:
    """A convex polytope in R^d given by its vertices and their incident faces: a view of
    one block of a :class:`PolytopeStore` (``Polytope(d, r)`` makes a store of its own).

    Faces ``k`` are half-spaces ``normals[k] . u <= offsets[k]``; faces ``0..2d-1``
    are the box faces, later faces are cuts and remember the chart that made them
    (``owners``).  ``masks`` is a (V, W) uint64 array: bit k of a row says the vertex
    lies on face k.  The array attributes are views of the store (read-only by contract).
    """

    __slots__ = ("store", "index")

    def __init__(self, d: int, r: float, store: PolytopeStore | None = None) -> None:
        self.store = PolytopeStore(d, r, capacity=1) if store is None else store
        self.index = self.store.new()

    @classmethod
    def in_store(cls, store: PolytopeStore, index: int) -> "Polytope":
        """The polytope ``index`` of ``store`` (a view: its arrays are the store's rows)."""
        p = cls.__new__(cls)
        p.store, p.index = store, index
        return p

    @property
    def d(self) -> int:
        return self.store.d

    @property
    def r(self) -> float:
        return self.store.r

    @property
    def vertices(self) -> np.ndarray:
        """(V, d) the vertices."""
        return self.store.vertices(self.index)

    @property
    def masks(self) -> np.ndarray:
        """(V, W) uint64 face bit sets of the vertices."""
        return self.store.masks(self.index)

    @property
    def normals(self) -> np.ndarray:
        """(F, d) the faces' normals."""
        return self.store.faces(self.index)[0]

    @property
    def offsets(self) -> np.ndarray:
        """(F,) the faces' offsets."""
        return self.store.faces(self.index)[1]

    @property
    def owners(self) -> np.ndarray:
        """(F,) the chart that made each face (-1 for the box's)."""
        return self.store.faces(self.index)[2]

    @property
    def n_faces(self) -> int:
        self.store.materialize(self.index)
        return int(self.store.arrays.fn[self.index])

    # -- queries -----------------------------------------------------------------
    def has_vertices(self) -> bool:
        """False for a lazy polytope of an atlas (its vertices are computed on first use:
        every query and cut of this view does it first, so it is never seen half-made)."""
        return not self.store.is_lazy(self.index)

    def n_vertices(self) -> int:
        self.store.materialize(self.index)
        return int(self.store.arrays.vn[self.index])

    def max_norm2(self) -> float:
        """Largest squared vertex norm (0 when empty)."""
        self.store.materialize(self.index)
        return float(self.store.arrays.maxn2[self.index])

    def _outside2(self) -> float:
        """Squared norm beyond which a vertex lies outside the ball (relative tolerance REL_TOL)."""
        return (self.r * (1.0 + REL_TOL)) ** 2

    def is_open(self) -> bool:
        """Whether some vertex lies outside the ball of radius r (False at once for a polytope released
        closed: cuts never reopen one)."""
        store = self.store
        if store.is_known_closed(self.index):
            return False
        was_lazy = store.is_lazy(self.index)
        store.materialize(self.index)
        is_open = bool(store.arrays.maxn2[self.index] > self._outside2())
        if was_lazy and not is_open:  # a lazy polytope found closed: released again at once
            store.release(self.index)
        return is_open

    def outside_direction(self) -> np.ndarray | None:
        """The unit vector toward the farthest vertex when it lies outside the ball (the
        direction Algorithm 1 expands in), else None; (d,)."""
        if self.store.is_known_closed(self.index):
            return None
        self.store.materialize(self.index)
        u = outside_direction(self.store.arrays, self.index, self._outside2())
        return u if u.size else None

    def contains(self, u: np.ndarray, tol: float | None = None) -> bool:
        """Whether the point u (d,) satisfies every face (within tol)."""
        tol = REL_TOL * self.r if tol is None else tol
        N, o, _ = self.store.faces(self.index)
        return bool(np.all(N @ u <= o + tol))

    # -- the cut -----------------------------------------------------------------
    def cut(self, normal: np.ndarray, offset: float, owner: int = -1) -> bool:
        """Intersect with the half-space ``normal . u <= offset``.

        Returns True when the polytope changed (some vertex was beyond the plane).
        """
        normal = np.ascontiguousarray(normal, dtype=float)
        norm = float(np.sqrt(normal @ normal))
        return self.store.cut(self.index, normal, float(offset), int(owner), REL_TOL * self.r * max(norm, 1.0))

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
        if offset > 0 and offset * offset > self.max_norm2() * cc * (1 + 1e-6):
            return False
        return self.store.cut(self.index, c, offset, int(owner), REL_TOL * self.r * max(cc ** 0.5, 1.0))

    # -- (de)serialisation ---------------------------------------------------------
    def face_lists(self) -> list[list[int]]:
        """For each vertex, the indices of the faces it lies on."""
        bits = np.unpackbits(np.ascontiguousarray(self.masks).view(np.uint8), axis=1,
                             bitorder="little")[:, : self.n_faces]
        return [np.flatnonzero(row).tolist() for row in bits]

    @classmethod
    def from_data(cls, d, r, vertices, masks, normals, offsets, owners,
                  store: PolytopeStore | None = None) -> "Polytope":
        """A polytope from its arrays (as :meth:`Atlas.save` writes them): vertices (V, d),
        face bit sets ``masks`` (V, W) uint64, and the faces' normals, offsets and owners;
        added to ``store`` when given."""
        store = PolytopeStore(d, r, capacity=1) if store is None else store
        return cls.in_store(store, store.add(vertices, masks, normals, offsets, owners))


# -- kernels ---------------------------------------------------------------------------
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
def _shared(M, i, o):
    """Number of faces vertex rows i and o of M both lie on."""
    c = 0
    for w in range(M.shape[1]):
        c += _popcount(M[i, w] & M[o, w])
    return c


@njit
def _faces_of(M, row, nf, out):
    """The faces (< nf) of vertex row ``row`` of M written into out, ascending; returns their number."""
    m = 0
    for w in range(M.shape[1]):
        x = M[row, w]
        while x != np.uint64(0):
            low = x & (~x + np.uint64(1))
            f = 64 * w + _popcount(low - np.uint64(1))
            if f < nf:
                out[m] = f
                m += 1
            x ^= low
    return m


@njit
def _key_hash(M, row, f):
    """A hash of vertex row ``row``'s face bit set without face f (an edge's key)."""
    h = np.uint64(0x9E3779B97F4A7C15)
    for w in range(M.shape[1]):
        x = M[row, w]
        if f // 64 == w:
            x &= ~(np.uint64(1) << np.uint64(f % 64))
        # xorshift mixing (no wrapping multiply: also clean as plain Python without numba)
        h ^= x
        h ^= h << np.uint64(13)
        h ^= h >> np.uint64(7)
        h ^= h << np.uint64(17)
    return h


@njit
def _same_key(M, i, fi, o, fo):
    """Whether rows i and o of M have the same face bit set once face fi is removed from i's and fo from o's."""
    for w in range(M.shape[1]):
        x = M[i, w]
        y = M[o, w]
        if fi // 64 == w:
            x &= ~(np.uint64(1) << np.uint64(fi % 64))
        if fo // 64 == w:
            y &= ~(np.uint64(1) << np.uint64(fo % 64))
        if x != y:
            return False
    return True


@njit
def _adjacent(M, a, n, i, o):
    """The combinatorial adjacency test of vertex rows ``a + i`` and ``a + o`` of M (among rows
    ``a .. a + n - 1``, the polytope's vertices): no other vertex lies on every face the two share."""
    W = M.shape[1]
    for k in range(n):
        if k == i or k == o:
            continue
        inside = True
        for w in range(W):
            x = M[a + i, w] & M[a + o, w]
            if M[a + k, w] & x != x:
                inside = False
                break
        if inside:
            return False
    return True


@njit
def _crossing_edges(M, a, n, s, tol, need, nf):
    """The (inside, outside) pairs of vertex rows ``a .. a + n - 1`` of M (signed distances s: inside
    below -tol, outside above tol) that share at least ``need`` of the faces ``0 .. nf - 1``, as an
    (ne, 2) array of row offsets sorted by inside then outside vertex: exactly the pairs, in the order,
    of the double loop over all (inside, outside) pairs (with the adjacency test below), at a fraction
    of its cost.

    A vertex on exactly ``need + 1`` faces is *simple*.  Two simple vertices share ``need`` faces
    exactly when dropping one face of each leaves the same set (the edge's key): each simple outside
    vertex's ``need + 1`` keys go into a hash table, each simple inside vertex looks its keys up
    (O(d) per vertex instead of O(n_out)).  A vertex on more (or fewer) faces, a degenerate one (a
    vertex that lay on an earlier cutting plane), is tested against every vertex of the other side, and
    a pair with a degenerate vertex is an edge only when no third vertex lies on every face the two share
    (:func:`_adjacent`: sharing ``need`` faces does not make an edge there, and the false edges' points
    would be extra "vertices", which multiply at every later cut).
    """
    simple = need + 1
    faces = np.empty(64 * M.shape[1], dtype=np.int64)
    n_out = 0
    for o in range(n):
        if s[o] > tol:
            n_out += 1
    # the simple outside vertices' keys, in an open-addressing table (vertex row offset, dropped face)
    size = 16
    while size < 2 * simple * n_out + 2:
        size *= 2
    mask = np.uint64(size - 1)
    T_v = np.full(size, -1, dtype=np.int64)
    T_f = np.empty(size, dtype=np.int64)
    T_h = np.empty(size, dtype=np.uint64)
    degen_out = np.empty(n_out, dtype=np.int64)
    n_degen = 0
    for o in range(n):
        if s[o] > tol:
            m = _faces_of(M, a + o, nf, faces)
            if m != simple:
                degen_out[n_degen] = o
                n_degen += 1
                continue
            for t in range(m):
                h = _key_hash(M, a + o, faces[t])
                slot = h & mask
                while T_v[slot] >= 0:
                    slot = (slot + np.uint64(1)) & mask
                T_v[slot] = o
                T_f[slot] = faces[t]
                T_h[slot] = h
    seen = np.full(n, -1, dtype=np.int64)  # the inside vertex that last tested each outside one
    found = np.empty(max(n_out, 1), dtype=np.int64)
    E = np.empty((max(simple * n_out, 8), 2), dtype=np.int64)
    ne = 0
    for i in range(n):
        if s[i] >= -tol:
            continue
        nfound = 0
        m = _faces_of(M, a + i, nf, faces)
        if m != simple:  # degenerate: every outside vertex
            for o in range(n):
                if s[o] > tol and _shared(M, a + i, a + o) >= need and _adjacent(M, a, n, i, o):
                    found[nfound] = o
                    nfound += 1
        else:
            for t in range(m):
                fi = faces[t]
                h = _key_hash(M, a + i, fi)
                slot = h & mask
                while T_v[slot] >= 0:
                    o = T_v[slot]
                    if T_h[slot] == h and seen[o] != i and _same_key(M, a + i, fi, a + o, T_f[slot]):
                        seen[o] = i
                        found[nfound] = o
                        nfound += 1
                    slot = (slot + np.uint64(1)) & mask
            for t in range(n_degen):
                o = degen_out[t]
                if _shared(M, a + i, a + o) >= need and _adjacent(M, a, n, i, o):
                    found[nfound] = o
                    nfound += 1
            # ascending (insertion sort: a handful of entries)
            for k in range(1, nfound):
                v = found[k]
                u = k
                while u > 0 and found[u - 1] > v:
                    found[u] = found[u - 1]
                    u -= 1
                found[u] = v
        if ne + nfound > E.shape[0]:
            E2 = np.empty((2 * (ne + nfound), 2), dtype=np.int64)
            E2[:ne] = E[:ne]
            E = E2
        for k in range(nfound):
            E[ne, 0] = i
            E[ne, 1] = found[k]
            ne += 1
    return E[:ne]


@njit
def cut_store(S, p, normal, offset, owner, tol, need):
    """Cut polytope p of the store S (:class:`StoreArrays`) by ``normal . u <= offset`` (normal (d,)).

    Vertices beyond the plane (by more than tol) go; those on it gain the new face (its owner
    ``owner``); each (inside, outside) pair sharing at least ``need`` (d - 1) faces is an edge and
    yields its intersection with the plane.  Returns UNCHANGED, CHANGED, or NEED_V / NEED_F /
    NEED_W (more vertex rows, face rows or mask words are needed: nothing was changed).
    """
    V, M, N2 = S.V, S.M, S.N2
    vs, vn, vc, maxn2, fn, tops = S.vs, S.vn, S.vc, S.maxn2, S.fn, S.tops
    a = vs[p]
    n = vn[p]
    d = V.shape[1]
    W = M.shape[1]
    s = np.empty(n)
    n_out = 0
    for i in range(n):
        acc = -offset
        for k in range(d):
            acc += V[a + i, k] * normal[k]
        s[i] = acc
        if acc > tol:
            n_out += 1
    if n_out == 0:
        return UNCHANGED
    face = fn[p]
    word = face // 64
    if word >= W:
        return NEED_W
    bit = np.uint64(1) << np.uint64(face % 64)
    m = 0
    for i in range(n):
        if s[i] <= tol:
            m += 1
    kept = m
    # the edges crossing the plane: (inside, outside) pairs sharing at least ``need`` faces
    E = _crossing_edges(M, a, n, s, tol, need, face)
    ne = E.shape[0]
    m = kept + ne
    if not _face_room(S, p):
        return NEED_F
    if m > vc[p] and tops[0] + 2 * m > V.shape[0]:
        tops[2] = 2 * m
        return NEED_V
    # the new vertices, computed from the old ones before any is overwritten
    SV = np.empty((m, d))
    SM = np.empty((m, W), dtype=np.uint64)
    t = 0
    for i in range(n):
        if s[i] <= tol:
            for k in range(d):
                SV[t, k] = V[a + i, k]
            for w in range(W):
                SM[t, w] = M[a + i, w]
            if s[i] >= -tol:
                SM[t, word] |= bit
            t += 1
    for e in range(ne):
        i, o = E[e, 0], E[e, 1]
        f = s[i] / (s[i] - s[o])
        for k in range(d):
            SV[t, k] = V[a + i, k] + f * (V[a + o, k] - V[a + i, k])
        for w in range(W):
            SM[t, w] = M[a + i, w] & M[a + o, w]
        SM[t, word] |= bit
        t += 1
    _append_face(S, p, normal, offset, owner)
    # the vertices, their block moved (twice the room) when they do not fit
    if m > vc[p]:
        vs[p] = tops[0]
        vc[p] = 2 * m
        tops[0] += vc[p]
    vn[p] = m
    maxn2[p] = _write_rows(V, M, N2, vs[p], SV, SM)
    return CHANGED


@njit
def _write_rows(V, M, N2, a, SV, SM):
    """Rows a.. of V, M, N2 set to the vertices SV, their bit sets SM (missing words 0) and
    squared norms; returns the largest squared norm."""
    mx = 0.0
    for t in range(SV.shape[0]):
        acc = 0.0
        for k in range(SV.shape[1]):
            V[a + t, k] = SV[t, k]
            acc += SV[t, k] * SV[t, k]
        for w in range(M.shape[1]):
            M[a + t, w] = SM[t, w] if w < SM.shape[1] else np.uint64(0)
        N2[a + t] = acc
        if acc > mx:
            mx = acc
    return mx


@njit
def _append_face(S, p, normal, offset, owner):
    """Face ``normal . u <= offset`` (its owner) appended to polytope p's faces, the block moved to
    the tops with twice the room when full (the caller checked there is room: :func:`_face_room`)."""
    FN, Fo, Fown, fs, fn, fc, tops = S.FN, S.Fo, S.Fown, S.fs, S.fn, S.fc, S.tops
    d = FN.shape[1]
    face = fn[p]
    if face == fc[p]:
        b0 = fs[p]
        nb = tops[1]
        for r in range(face):
            for k in range(d):
                FN[nb + r, k] = FN[b0 + r, k]
            Fo[nb + r] = Fo[b0 + r]
            Fown[nb + r] = Fown[b0 + r]
        fs[p] = nb
        fc[p] = 2 * fc[p] + 4  # (+4: room even for a block that had none)
        tops[1] += fc[p]
    b = fs[p] + face
    for k in range(d):
        FN[b, k] = normal[k]
    Fo[b] = offset
    Fown[b] = owner
    fn[p] = face + 1


@njit
def _face_room(S, p):
    """Whether polytope p can take one more face (:func:`_append_face`) without the arrays growing;
    when not, the face rows its moved block needs go to ``tops[3]``."""
    if S.fn[p] == S.fc[p] and S.tops[1] + 2 * S.fc[p] + 4 > S.FN.shape[0]:
        S.tops[3] = 2 * S.fc[p] + 4
        return False
    return True


@njit
def add_lazy(S, p, box):
    """Polytope p of the store S as a lazy box: the box's faces (and ``box.spare`` more face rows)
    at the tops of the face arrays, no vertex rows; :func:`push_cut` then records its cuts and
    :func:`replay_cuts` computes its vertices.  CHANGED, or NEED_F."""
    FN, Fo, Fown = S.FN, S.Fo, S.Fown
    BN, half, spare = box.N, box.half, box.spare
    nf, d = BN.shape
    if S.tops[1] + nf + spare > FN.shape[0]:
        S.tops[3] = nf + spare
        return NEED_F
    b = S.tops[1]
    for f in range(nf):
        for k in range(d):
            FN[b + f, k] = BN[f, k]
        Fo[b + f] = half
        Fown[b + f] = -1
    S.vs[p], S.vn[p], S.vc[p] = S.tops[0], 0, 0
    S.fs[p], S.fn[p], S.fc[p] = b, nf, nf + spare
    S.maxn2[p] = np.inf  # unknown: every quick rejection declines, and the chart counts as open
    S.lazy[p] = 1
    S.tops[1] += nf + spare
    return CHANGED


@njit
def push_cut(S, p, c, cc, owner):
    """Record the equal-ball cut ``c . u <= cc / 2`` (as :func:`equal_ball_cut` would make it) as a
    pending half-space of the lazy polytope p: CHANGED, or NEED_F; UNCHANGED when the plane lies
    beyond ``sqrt(maxn2[p])`` (a bound on p's vertex norms: infinite for a new lazy polytope, the
    last one for a released closed one), where the eager cut would have been skipped as well."""
    if cc > 4.0 * S.maxn2[p] * (1 + 1e-6):
        return UNCHANGED
    if not _face_room(S, p):
        return NEED_F
    _append_face(S, p, c, 0.5 * cc, owner)
    return CHANGED


@njit
def replay_cuts(S, p, box, PN, Po, Pown, rel_tol, need, state):
    """The vertices of the lazy polytope p: the box (:func:`add_box`, new rows at the tops) cut by its
    pending half-spaces ``PN[t] . u <= Po[t]`` (owners Pown) in order, each by :func:`equal_ball_cut`
    with ``cc = 2 Po[t]``: exactly the cuts, with the same skips and tolerances, that the eager
    coordination would have made, hence the same polytope.  ``state[0]``: the next pending cut (-1:
    the box first); a step that needs room returns its status (grow the store and call again);
    UNCHANGED when done (p is no longer lazy)."""
    if state[0] < 0:
        code = add_box(S, p, box)
        if code > CHANGED:
            return code
        state[0] = 0
    for t in range(state[0], PN.shape[0]):
        code = equal_ball_cut(S, p, PN[t], 2.0 * Po[t], Pown[t], rel_tol, need)
        if code > CHANGED:
            state[0] = t
            return code
    state[0] = PN.shape[0]
    return UNCHANGED


@njit
def add_box(S, p, box):
    """Polytope p of the store S (:class:`StoreArrays`) as the initial box (a :class:`Box`) at the
    tops of the arrays, with room for twice its vertices and ``box.spare`` more faces: CHANGED, or
    the room it needs (NEED_V, NEED_F)."""
    V, M, N2, FN, Fo, Fown = S.V, S.M, S.N2, S.FN, S.Fo, S.Fown
    vs, vn, vc, maxn2, fs, fn, fc, tops = S.vs, S.vn, S.vc, S.maxn2, S.fs, S.fn, S.fc, S.tops
    BV, BM, BN, half, spare = box.V, box.M, box.N, box.half, box.spare
    nv, d = BV.shape
    if tops[0] + 2 * nv > V.shape[0]:
        tops[2] = 2 * nv
        return NEED_V
    if tops[1] + BN.shape[0] + spare > FN.shape[0]:
        tops[3] = BN.shape[0] + spare
        return NEED_F
    a = tops[0]
    mx = _write_rows(V, M, N2, a, BV, BM)
    nf = BN.shape[0]
    b = tops[1]
    for f in range(nf):
        for k in range(d):
            FN[b + f, k] = BN[f, k]
        Fo[b + f] = half
        Fown[b + f] = -1
    vs[p], vn[p], vc[p] = a, nv, 2 * nv
    fs[p], fn[p], fc[p] = b, nf, nf + spare
    maxn2[p] = mx
    S.lazy[p] = 0
    tops[0] += 2 * nv
    tops[1] += nf + spare
    return CHANGED


@njit
def outside_direction(S, p, thr):
    """V[k] / |V[k]| (d,) for the first vertex k of polytope p of the store S whose squared norm is
    within TIE_RTOL of the largest, when that exceeds thr; else an empty array.  (Vertices tied in
    exact arithmetic, e.g. mirror images, differ by rounding: the relative window makes the choice
    the same for equations that agree to rounding, e.g. derivatives by another exact method.)"""
    V, N2, vs, vn = S.V, S.N2, S.vs, S.vn
    a = vs[p]
    bn = -1.0
    for i in range(vn[p]):
        if N2[a + i] > bn:
            bn = N2[a + i]
    if vn[p] == 0 or not bn > thr:
        return np.empty(0)
    lim = bn * (1.0 - TIE_RTOL)
    best = 0
    for i in range(vn[p]):
        if N2[a + i] >= lim:
            best = i
            break
    d = V.shape[1]
    out = np.empty(d)
    s = 0.0
    for k in range(d):
        s += V[a + best, k] * V[a + best, k]
    s = np.sqrt(s)
    for k in range(d):
        out[k] = V[a + best, k] / s
    return out


@njit
def equal_ball_cut(S, p, c, cc, owner, rel_tol, need):
    """Cut polytope p of the store S by the bisector plane ``c . u <= cc / 2`` of an equal ball
    centered at c (d,) (squared norm cc); a plane beyond every vertex is skipped.  The tolerance is
    ``rel_tol max(|c|, 1)``; status as :func:`cut_store`."""
    if cc > 4.0 * S.maxn2[p] * (1 + 1e-6):
        return UNCHANGED
    nrm = np.sqrt(cc)
    tol = rel_tol * (nrm if nrm > 1.0 else 1.0)
    return cut_store(S, p, c, 0.5 * cc, owner, tol, need)
