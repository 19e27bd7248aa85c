"""The coarse quad mesh: a typed planar graph over a half-edge map.

A `QuadMesh` holds vertices (stable integer keys, plane coordinates), faces (stable integer keys,
counter-clockwise vertex cycles) and the half-edge map ``halfedge[u][v] -> face or None`` in the
manner of compas: the half-edge ``u -> v`` belongs to the face that traverses ``u -> v``; ``None``
marks the boundary side of a boundary edge.

Pseudo-quads are stored as triangles with their pole in ``face_pole`` (the 2019+ convention of
the authors' code), never as a face with a repeated vertex, so every half-edge stays unique.

Every mutation goes through a handful of primitives (`add_vertex`, `delete_vertex`, `add_face`,
`delete_face`, `insert_on_side`, `set_position`) that write an undo journal when a transaction is
open (`transaction`). A rewrite that fails rolls back to the exact previous state, keys and key
counters included. Each primitive costs O(size of the face), never O(mesh).

Examples
--------
>>> m = QuadMesh.from_vertices_and_faces(
...     {0: (0, 0, 0), 1: (1, 0, 0), 2: (1, 1, 0), 3: (0, 1, 0)}, {0: [0, 1, 2, 3]})
>>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
(4, 4, 1)
>>> m.halfedge[0][1], m.halfedge[1][0] is None
(0, True)
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterable, Iterator, Mapping, Sequence

from topofind.errors import RewriteError

from .attributes import FEATURE, XYZ

__all__ = ["QuadMesh", "MeshError"]


class MeshError(RewriteError, ValueError):
    """A mesh cannot be built or changed as asked (non-manifold edge, unknown key, ...): bad input."""

    exit_code = 2


class QuadMesh:
    """A coarse quad mesh with stable keys, pseudo-quads and an undo journal.

    Attributes
    ----------
    vertex : dict[int, dict]
        Vertex key -> attributes; ``"xyz"`` (a 3-tuple of floats, plane coordinates with z)
        is always present; ``"feature"`` marks a designer's point feature.
    face : dict[int, list[int]]
        Face key -> counter-clockwise vertex cycle.
    face_pole : dict[int, int]
        Pseudo-quad face key -> its pole vertex (the face is a triangle).
    halfedge : dict[int, dict[int, int | None]]
        ``halfedge[u][v]`` is the face traversing ``u -> v``, or None on the boundary side.
    hanging : dict[int, set[int]]
        Face key -> vertices inserted on its sides that are not its corners (transient: only
        between a local rewrite and the end of the propagation).
    """

    def __init__(self) -> None:
        self.vertex: dict[int, dict] = {}
        self.face: dict[int, list[int]] = {}
        self.face_pole: dict[int, int] = {}
        self.halfedge: dict[int, dict[int, int | None]] = {}
        self.hanging: dict[int, set[int]] = {}
        self.attributes: dict = {}
        self._next_vertex = 0
        self._next_face = 0
        self._n_edges = 0
        self._pole_faces: dict[int, int] = {}  # pole vertex -> number of its pseudo-quads
        self._journal: list | None = None

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_vertices_and_faces(
        cls,
        vertices: Mapping[int, Sequence[float]],
        faces: Mapping[int, Sequence[int]] | Sequence[Sequence[int]],
        poles: Mapping[int, int] | None = None,
        features: Iterable[int] = (),
        next_vertex_key: int | None = None,
        next_face_key: int | None = None,
    ) -> "QuadMesh":
        """Build a mesh from vertex positions and face cycles.

        Parameters
        ----------
        vertices : mapping of int to (x, y) or (x, y, z)
        faces : mapping of face key to vertex cycle, or a sequence of cycles (keys 0, 1, ...)
        poles : mapping of face key to pole vertex, for pseudo-quads (triangles)
        features : vertex keys that are designer point features
        next_vertex_key, next_face_key : int, optional
            Key counters to resume from (files keep them so keys are never reused).

        Raises
        ------
        MeshError
            On a face naming an unknown vertex, a repeated vertex, a non-manifold edge, or a pole
            that is not a vertex of its face.
        """
        mesh = cls()
        for key, xyz in vertices.items():
            mesh.add_vertex(xyz, key=int(key))
        if not isinstance(faces, Mapping):
            faces = dict(enumerate(faces))
        poles = dict(poles or {})
        for fkey, cycle in faces.items():
            mesh.add_face(list(cycle), key=int(fkey), pole=poles.pop(fkey, None))
        if poles:
            raise MeshError(f"pole given for unknown face(s) {sorted(poles)}")
        for v in features:
            if v not in mesh.vertex:
                raise MeshError(f"feature vertex {v} is not a vertex of the mesh")
            mesh.vertex[v][FEATURE] = True
        if next_vertex_key is not None:
            mesh._next_vertex = max(mesh._next_vertex, int(next_vertex_key))
        if next_face_key is not None:
            mesh._next_face = max(mesh._next_face, int(next_face_key))
        return mesh

    def copy(self) -> "QuadMesh":
        """A deep copy (no journal)."""
        other = QuadMesh()
        # the methods' copies in comprehensions (faster here than dict(zip(map(...)))): enumeration
        # copies a mesh per attempt; the key orders stay those of this mesh
        other.vertex = {k: a.copy() for k, a in self.vertex.items()}
        other.face = {k: c.copy() for k, c in self.face.items()}
        other.face_pole = self.face_pole.copy()
        other.halfedge = {u: nbrs.copy() for u, nbrs in self.halfedge.items()}
        other.hanging = {f: set(h) for f, h in self.hanging.items()} if self.hanging else {}
        other.attributes = self.attributes.copy()
        other._next_vertex = self._next_vertex
        other._next_face = self._next_face
        other._n_edges = self._n_edges
        other._pole_faces = dict(self._pole_faces)
        return other

    def state(self) -> tuple:
        """A comparable snapshot of everything that defines the mesh (for bit-for-bit checks)."""
        return (
            {k: dict(a) for k, a in self.vertex.items()},
            {k: tuple(c) for k, c in self.face.items()},
            dict(self.face_pole),
            {u: dict(n) for u, n in self.halfedge.items()},
            {f: frozenset(h) for f, h in self.hanging.items() if h},
            self._next_vertex,
            self._next_face,
            self._n_edges,
        )

    # ------------------------------------------------------------------ counts

    def number_of_vertices(self) -> int:
        return len(self.vertex)

    def number_of_faces(self) -> int:
        return len(self.face)

    def number_of_edges(self) -> int:
        return self._n_edges

    def euler(self) -> int:
        """The Euler characteristic V - E + F."""
        return len(self.vertex) - self._n_edges + len(self.face)

    @property
    def next_vertex_key(self) -> int:
        return self._next_vertex

    @property
    def next_face_key(self) -> int:
        return self._next_face

    # ------------------------------------------------------------------ journal

    @contextmanager
    def transaction(self) -> Iterator[None]:
        """Group mutations; on an exception, undo them all and re-raise.

        Transactions nest: an inner failure that the caller catches rolls back only the inner part.
        """
        outer = self._journal
        self._journal = []
        try:
            yield
        except BaseException:
            self._rollback(self._journal)
            self._journal = outer
            raise
        else:
            if outer is not None:
                outer.extend(self._journal)
            self._journal = outer

    def _log(self, entry: tuple) -> None:
        if self._journal is not None:
            self._journal.append(entry)

    def _rollback(self, journal: list) -> None:
        saved, self._journal = self._journal, None
        try:
            for entry in reversed(journal):
                op = entry[0]
                if op == "add_vertex":
                    _, key, prev_next = entry
                    self._delete_vertex_raw(key)
                    self._next_vertex = prev_next
                elif op == "delete_vertex":
                    _, key, attr, nbrs = entry
                    self.vertex[key] = attr
                    self.halfedge[key] = nbrs
                elif op == "add_face":
                    _, key, prev_next = entry
                    self._delete_face_raw(key)
                    self._next_face = prev_next
                elif op == "delete_face":
                    _, key, cycle, pole, hanging = entry
                    self._add_face_raw(key, cycle, pole)
                    if hanging:
                        self.hanging[key] = hanging
                elif op == "insert":
                    self._undo_insert(*entry[1:])
                elif op == "attr":
                    _, key, name, old = entry
                    if old is _MISSING:
                        self.vertex[key].pop(name, None)
                    else:
                        self.vertex[key][name] = old
                else:  # pragma: no cover - a journal entry we do not know is a bug
                    raise AssertionError(op)
        finally:
            self._journal = saved

    # ------------------------------------------------------------------ primitives

    def add_vertex(self, xyz: Sequence[float], key: int | None = None, **attr) -> int:
        """Add a vertex at plane position ``xyz`` (2 or 3 coordinates); return its key."""
        if key is None:
            key = self._next_vertex
        elif key in self.vertex:
            raise MeshError(f"vertex {key} already exists")
        elif key < 0:
            raise MeshError(f"vertex key {key} is negative")
        n = len(xyz)
        if n == 3:
            xyz = (float(xyz[0]), float(xyz[1]), float(xyz[2]))
        elif n == 2:
            xyz = (float(xyz[0]), float(xyz[1]), 0.0)
        else:
            raise MeshError(f"vertex {key}: expected 2 or 3 coordinates, got {n}")
        prev_next = self._next_vertex
        attr[XYZ] = xyz
        self.vertex[key] = attr
        self.halfedge[key] = {}
        if key >= prev_next:
            self._next_vertex = key + 1
        if self._journal is not None:
            self._journal.append(("add_vertex", key, prev_next))
        return key

    def _add_point(self, xyz: tuple[float, float, float]) -> int:
        """`add_vertex` of a new key at a position already made of three floats (no attributes).

        The rewrite's and the propagation's new vertices, a score per attempt: the same writes as
        ``add_vertex(xyz)``, without its checks and conversions (which cannot fail here).
        """
        key = self._next_vertex
        self.vertex[key] = {XYZ: xyz}
        self.halfedge[key] = {}
        self._next_vertex = key + 1
        if self._journal is not None:
            self._journal.append(("add_vertex", key, key))
        return key

    def delete_vertex(self, key: int) -> None:
        """Delete an isolated vertex (one that no face uses)."""
        nbrs = self.halfedge.get(key)
        if nbrs is None:
            raise MeshError(f"no vertex {key}")
        if nbrs:
            raise MeshError(f"vertex {key} is still used by faces")
        self._log(("delete_vertex", key, self.vertex[key], nbrs))
        self._delete_vertex_raw(key)

    def _delete_vertex_raw(self, key: int) -> None:
        del self.vertex[key]
        del self.halfedge[key]

    def set_position(self, key: int, xyz: Sequence[float]) -> None:
        self.set_vertex_attribute(key, XYZ, tuple(float(c) for c in xyz))

    def set_vertex_attribute(self, key: int, name: str, value) -> None:
        attr = self.vertex[key]
        self._log(("attr", key, name, attr.get(name, _MISSING)))
        attr[name] = value

    def add_face(self, cycle: list[int], key: int | None = None, pole: int | None = None) -> int:
        """Add a face with a counter-clockwise cycle; ``pole`` makes a triangle a pseudo-quad."""
        if key is None:
            key = self._next_face
        elif key in self.face:
            raise MeshError(f"face {key} already exists")
        n = len(cycle)
        if n < 3:
            raise MeshError(f"face {key}: a face needs at least 3 vertices, got {cycle}")
        if len(set(cycle)) != n:
            raise MeshError(f"face {key}: repeated vertex in {cycle}")
        if pole is not None and pole not in cycle:
            raise MeshError(f"face {key}: pole {pole} is not a vertex of {cycle}")
        outs = list(map(self.halfedge.get, cycle))  # the vertices' half-edge rows (None: unknown)
        if n == 4 and None not in outs:  # the common case in one test; the loop below says what is wrong
            a, b, c, d = cycle
            oa, ob, oc, od = outs
            if oa.get(b) is None and ob.get(c) is None and oc.get(d) is None and od.get(a) is None:
                n = 0
        for i in range(n):
            out = outs[i]
            if out is None:
                raise MeshError(f"face {key}: unknown vertex {cycle[i]}")
            v = cycle[i + 1 - n]
            if out.get(v) is not None:
                u = cycle[i]
                raise MeshError(
                    f"face {key}: edge {u}-{v} would have two faces on the same side "
                    f"(face {out[v]} already traverses {u}->{v}); the mesh would not be manifold"
                )
        prev_next = self._next_face
        self._add_face_raw(key, list(cycle), pole, outs)
        if key >= prev_next:
            self._next_face = key + 1
        if self._journal is not None:
            self._journal.append(("add_face", key, prev_next))
        return key

    def _add_face_raw(self, key: int, cycle: list[int], pole: int | None, outs: list | None = None) -> None:
        if outs is None:
            outs = list(map(self.halfedge.__getitem__, cycle))
        self.face[key] = cycle
        # halfedge[u] has v exactly when halfedge[v] has u (every primitive writes both), so a
        # side's edge is new when its far end does not know u. Quads are unrolled: enumeration
        # adds about twenty faces per attempt. The sides go in cycle order, as the general loop's
        # (the rows' key orders are part of the mesh: later steps iterate them)
        added = 0
        if len(cycle) == 4:
            a, b, c, d = cycle
            oa, ob, oc, od = outs
            if a not in ob:
                ob[a] = None
                added += 1
            oa[b] = key
            if b not in oc:
                oc[b] = None
                added += 1
            ob[c] = key
            if c not in od:
                od[c] = None
                added += 1
            oc[d] = key
            if d not in oa:
                oa[d] = None
                added += 1
            od[a] = key
        else:
            n = len(cycle)
            for i in range(n):
                u = cycle[i]
                back = outs[i + 1 - n]
                if u not in back:
                    back[u] = None
                    added += 1
                outs[i][cycle[i + 1 - n]] = key
        self._n_edges += added
        if pole is not None:
            self.face_pole[key] = pole
            self._pole_faces[pole] = self._pole_faces.get(pole, 0) + 1

    def delete_face(self, key: int) -> list[int]:
        """Delete a face (its vertices stay); return its cycle."""
        cycle = self.face.get(key)
        if cycle is None:
            raise MeshError(f"no face {key}")
        if self._journal is not None:  # built only when journalled: attempts on copies run without
            self._journal.append(("delete_face", key, list(cycle), self.face_pole.get(key), self.hanging.get(key)))
        self._delete_face_raw(key)
        return cycle

    def _delete_face_raw(self, key: int) -> None:
        cycle = self.face.pop(key)
        outs = list(map(self.halfedge.__getitem__, cycle))
        removed = 0
        u, out = cycle[-1], outs[-1]
        for v, back in zip(cycle, outs):  # the side u -> v (in any order: deletions keep key orders)
            if back[u] is None:  # no face on the other side: the edge goes
                del out[v]
                del back[u]
                removed += 1
            else:
                out[v] = None
            u, out = v, back
        self._n_edges -= removed
        pole = self.face_pole.pop(key, None)
        if pole is not None:
            left = self._pole_faces[pole] - 1
            if left:
                self._pole_faces[pole] = left
            else:
                del self._pole_faces[pole]
        self.hanging.pop(key, None)

    def insert_on_side(self, fkey: int, u: int, v: int, new: Sequence[int]) -> None:
        """Insert the vertices ``new`` (in order from u to v) on the side ``u -> v`` of a face.

        The inserted vertices are recorded as hanging in that face: they are not its corners, and
        the propagation re-grids the face from its corners. Done in place: O(len(new)).
        """
        cycle = self.face[fkey]
        i = cycle.index(u)
        if cycle[i + 1 - len(cycle)] != v:
            raise MeshError(f"face {fkey} does not traverse {u}->{v}")
        he = self.halfedge
        path = [u, *new, v]
        for k in range(len(path) - 1):
            p, q = path[k], path[k + 1]
            out = he.get(p)
            if out is None or q not in he:
                raise MeshError(f"face {fkey}: unknown vertex in {path}")
            if out.get(q) is not None:
                raise MeshError(
                    f"face {fkey}: edge {p}-{q} would have two faces on the same side "
                    f"(face {out[q]} already traverses {p}->{q}); the mesh would not be manifold"
                )
        old_hanging = self.hanging.get(fkey)
        if self._journal is not None:
            self._journal.append(("insert", fkey, i, len(new), u, v, set(old_hanging) if old_hanging else None))
        self._detach_edge(u, v)
        for k in range(len(path) - 1):
            self._attach_edge(path[k], path[k + 1], fkey)
        cycle[i + 1 : i + 1] = new
        hanging = set(old_hanging) if old_hanging else set()
        hanging.update(new)
        self.hanging[fkey] = hanging

    def _detach_edge(self, p: int, q: int) -> None:
        """Remove the face side p -> q (the edge goes if no face is left on the other side)."""
        he = self.halfedge
        if he[q].get(p) is None:
            del he[p][q]
            he[q].pop(p, None)
            self._n_edges -= 1
        else:
            he[p][q] = None

    def _attach_edge(self, p: int, q: int, fkey: int) -> None:
        he = self.halfedge
        if q not in he[p] and p not in he[q]:
            self._n_edges += 1
        he[p][q] = fkey
        if p not in he[q]:
            he[q][p] = None

    def _undo_insert(self, fkey, i, k, u, v, old_hanging) -> None:
        cycle = self.face[fkey]
        path = [u, *cycle[i + 1 : i + 1 + k], v]
        for p, q in zip(path, path[1:]):
            self._detach_edge(p, q)
        del cycle[i + 1 : i + 1 + k]
        self._attach_edge(u, v, fkey)
        if old_hanging:
            self.hanging[fkey] = old_hanging
        else:
            self.hanging.pop(fkey, None)

    # ------------------------------------------------------------------ local queries

    def vertices(self) -> list[int]:
        return sorted(self.vertex)

    def faces(self) -> list[int]:
        return sorted(self.face)

    def edges(self) -> list[tuple[int, int]]:
        """Every edge once, as (u, v) with u < v, sorted."""
        return sorted((u, v) for u, nbrs in self.halfedge.items() for v in nbrs if u < v)

    def xyz(self, key: int) -> tuple[float, float, float]:
        return self.vertex[key][XYZ]

    def neighbours(self, key: int) -> list[int]:
        return list(self.halfedge[key])

    def valence(self, key: int) -> int:
        """Number of distinct neighbours (a pole's degenerate side is not an edge here)."""
        return len(self.halfedge[key])

    def has_edge(self, u: int, v: int) -> bool:
        return v in self.halfedge.get(u, ())

    def edge_faces(self, u: int, v: int) -> tuple[int | None, int | None]:
        """The faces traversing u->v and v->u (None on the boundary side)."""
        return self.halfedge[u][v], self.halfedge[v][u]

    def is_boundary_edge(self, u: int, v: int) -> bool:
        return self.halfedge[u][v] is None or self.halfedge[v][u] is None

    def is_boundary_vertex(self, key: int) -> bool:
        he = self.halfedge
        for w, f in he[key].items():
            if f is None or he[w][key] is None:
                return True
        return False

    def is_corner(self, key: int) -> bool:
        """A convex corner: a boundary vertex with two neighbours."""
        return self.valence(key) == 2 and self.is_boundary_vertex(key)

    def is_pole(self, key: int) -> bool:
        return key in self._pole_faces

    def is_pseudo_quad(self, fkey: int) -> bool:
        return fkey in self.face_pole

    def is_full_pole(self, key: int) -> bool:
        """Every face around the pole is one of its pseudo-quads."""
        n_faces = sum(1 for f in self.halfedge[key].values() if f is not None)
        return self._pole_faces.get(key, 0) == n_faces

    def poles(self) -> list[int]:
        return sorted(self._pole_faces)

    def vertex_faces(self, key: int) -> list[int]:
        """The faces around a vertex (unordered)."""
        return [f for f in self.halfedge[key].values() if f is not None]

    def vertex_kind(self, key: int) -> str:
        """'pole', 'corner', 'boundary' or 'interior' (a feature is an attribute on top)."""
        if self.is_pole(key):
            return "pole"
        if self.is_boundary_vertex(key):
            return "corner" if self.valence(key) == 2 else "boundary"
        return "interior"

    def face_kind(self, fkey: int) -> str:
        """'quad', 'pseudo_quad' or 'other' (an n-gon, only transient inside a rewrite)."""
        if fkey in self.face_pole:
            return "pseudo_quad" if len(self.face[fkey]) == 3 else "other"
        return "quad" if len(self.face[fkey]) == 4 else "other"

    def face_corners(self, fkey: int) -> list[int]:
        """The face's corners in cycle order: its vertices that are not hanging."""
        hanging = self.hanging.get(fkey)
        cycle = self.face[fkey]
        if not hanging:
            return list(cycle)
        return [v for v in cycle if v not in hanging]

    def _repr_html_(self) -> str:
        """The interactive viewer inline in a notebook (`topofind.viewer.notebook`)."""
        from topofind.viewer.notebook import mesh_html

        return mesh_html(self)

    def __repr__(self) -> str:
        return (
            f"<QuadMesh V={len(self.vertex)} E={self._n_edges} F={len(self.face)} "
            f"poles={len(self._pole_faces)}>"
        )


class _Missing:
    __slots__ = ()

    def __repr__(self) -> str:  # pragma: no cover
        return "<missing>"


_MISSING = _Missing()
