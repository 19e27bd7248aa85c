"""Extraction of the coarse quad mesh from the skeleton (docs/algorithms.md §4.5, §4.6).

The decomposition polylines (kept branches, grafts, boundary pieces) form a planar graph whose
rotation system (the counter-clockwise order of the edges around every vertex) is read from the
triangulation, never from geometric keys: around a node cluster, edges are ordered by their
place on the cluster's polygon (an exit edge for a branch, a polygon vertex for a graft); around
a boundary sample, grafts are ordered by the wedge of the Delaunay triangle they leave from, the
piece towards the next split first and the piece towards the previous split last. Faces are
traced with the face on the left (so they come out counter-clockwise); the faces made only of
reversed boundary pieces (the outside and the holes) are dropped.

Guards applied on the graph, until none applies:

* a triangle with one boundary vertex: the vertex is duplicated along the boundary (case 1);
* a triangle with two boundary vertices joined by a boundary piece: merged (case 2);
* a triangle with a point feature: a pseudo-quad with its pole there;
* a quad with a point feature: split along the diagonal from it into two pseudo-quads.

Curve features: the two copies of every slit vertex are welded into one coarse vertex by their
identity (``weld_map``), and the two slit edges into one interior edge; a free curve end is a pole.

Every coarse edge keeps the polyline it came from (``mesh.attributes["edge_polylines"]``).
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from topofind.engine.attributes import DECOMPOSITION_FIXES, EDGE_POLYLINES, FEATURE_CURVE, FEATURE_CURVES
from topofind.engine.mesh import MeshError, QuadMesh

from .medial_axis import DecompositionError, Skeleton

__all__ = ["CoarseGraph", "graph_from_skeleton", "extract_mesh"]


class CoarseGraph:
    """A planar graph with a rotation system; half-edge ``2e`` runs u -> v of edge e, ``2e+1`` back."""

    def __init__(self) -> None:
        self.pos: list[np.ndarray] = []
        self.role: list[str] = []
        self.sample: list[int] = []
        self.loop: list[int] = []
        self.edges: list = []  # [u, v, polyline (k, 2) from u to v, kind] or None
        self.rot: list[list[int]] = []
        self.fixes: Counter = Counter()
        self.ident: list[int] = []  # curve point identity (copies share it), else -1
        self.curve: list[int] = []  # curve feature index, else -1
        self.curve_t: list[float] = []

    def add_vertex(self, xy, role: str, sample: int = -1, loop: int = -1, ident: int = -1,
                   curve: int = -1, curve_t: float = -1.0) -> int:  # fmt: skip
        self.pos.append(np.asarray(xy, float))
        self.role.append(role)
        self.sample.append(int(sample))
        self.loop.append(int(loop))
        self.rot.append([])
        self.ident.append(int(ident))
        self.curve.append(int(curve))
        self.curve_t.append(float(curve_t))
        return len(self.pos) - 1

    def add_edge(self, u: int, v: int, poly: np.ndarray, kind: str) -> int:
        self.edges.append([u, v, np.asarray(poly, float), kind])
        return len(self.edges) - 1

    def origin(self, h: int) -> int:
        e = self.edges[h >> 1]
        return e[0] if h % 2 == 0 else e[1]

    def dest(self, h: int) -> int:
        e = self.edges[h >> 1]
        return e[1] if h % 2 == 0 else e[0]

    def is_boundary_vertex(self, v: int) -> bool:
        return self.loop[v] >= 0

    def is_pole(self, v: int) -> bool:
        return self.role[v] == "pole"

    def is_curve_end(self, v: int) -> bool:
        return self.role[v] == "curve_end"

    def weld_map(self) -> list[int]:
        """Vertex -> its welded representative: the copies of a curve point become one."""
        first: dict[int, int] = {}
        out = list(range(len(self.pos)))
        for v, i in enumerate(self.ident):
            if i >= 0:
                out[v] = first.setdefault(i, v)
        return out

    def trace(self) -> list[list[int]]:
        """Faces as half-edge cycles (face on the left); outside and hole faces dropped."""
        where = {}
        for v, r in enumerate(self.rot):
            for i, h in enumerate(r):
                where[h] = (v, i)
        seen = set()
        faces = []
        for e, ed in enumerate(self.edges):
            if ed is None:
                continue
            for h0 in (2 * e, 2 * e + 1):
                if h0 in seen:
                    continue
                cyc = []
                h = h0
                while h not in seen:
                    seen.add(h)
                    cyc.append(h)
                    v, i = where[h ^ 1]
                    r = self.rot[v]
                    h = r[(i - 1) % len(r)]
                    if len(cyc) > 4 * len(self.edges) + 4:
                        raise DecompositionError("face tracing does not close (inconsistent rotation system)")
                if h != h0:
                    raise DecompositionError("face tracing met a half-edge twice (inconsistent rotation system)")
                if all(self.edges[x >> 1][3] == "boundary" and x % 2 == 1 for x in cyc):
                    continue
                faces.append(cyc)
        return faces

    # ------------------------------------------------------------------ guards

    def _move_end(self, h: int, new_v: int) -> None:
        """Make half-edge h start at new_v (and move its polyline end there)."""
        ed = self.edges[h >> 1]
        if h % 2 == 0:
            ed[0] = new_v
            ed[2] = ed[2].copy()
            ed[2][0] = self.pos[new_v]
        else:
            ed[1] = new_v
            ed[2] = ed[2].copy()
            ed[2][-1] = self.pos[new_v]

    def duplicate_boundary_vertex(self, face: list[int], spacing: float) -> None:
        """Case 1: triangle with one boundary vertex B; B' takes the faces on B's previous side."""
        verts = [self.origin(h) for h in face]
        bi = [i for i, v in enumerate(verts) if self.is_boundary_vertex(v)][0]
        B = verts[bi]
        h_in = face[bi - 1]
        r = self.rot[B]
        i = r.index(h_in ^ 1)
        L, R = r[:i], r[i:]
        h_p = R[-1]
        ep = self.edges[h_p >> 1]
        if ep[3] != "boundary" or h_p % 2 != 1 or not L or self.edges[L[0] >> 1][3] != "boundary":
            raise DecompositionError("triangle with one boundary vertex: unexpected edges around it")
        poly = ep[2]  # from the previous split to B
        seg = np.hypot(*np.diff(poly, axis=0).T)
        total = float(seg.sum())
        others = [self.pos[v] for v in verts if v != B]
        span = float(np.linalg.norm(others[0] - others[1]))
        delta = min(0.35 * total, max(0.5 * span, 0.5 * spacing))
        s = np.concatenate([[0.0], np.cumsum(seg)])
        target = total - delta
        j = int(np.searchsorted(s, target, side="right") - 1)
        j = min(max(j, 0), len(seg) - 1)
        f = (target - s[j]) / seg[j] if seg[j] > 0 else 0.0
        Q = poly[j] + f * (poly[j + 1] - poly[j])
        B2 = self.add_vertex(Q, "B", -1, self.loop[B])
        first = np.vstack([poly[: j + 1], Q[None]])
        second = np.vstack([Q[None], poly[j + 1 :]])
        ep[2] = first
        ep[1] = B2
        e_new = self.add_edge(B2, B, second, "boundary")
        for h in R[:-1]:
            self._move_end(h, B2)
        self.rot[B2] = [2 * e_new] + R
        self.rot[B] = L + [2 * e_new + 1]
        self.fixes["triangle: boundary vertex duplicated"] += 1

    def merge_boundary_pair(self, face: list[int]) -> bool:
        """Case 2: triangle (S, B1, B2) with B1 -> B2 a boundary piece: merge B1 and B2."""
        hb = None
        for k, h in enumerate(face):
            ed = self.edges[h >> 1]
            if ed[3] == "boundary" and h % 2 == 0:
                hb, kb = h, k
        if hb is None:
            return False
        h_a = face[kb - 1]  # S -> B1
        h_c = face[(kb + 1) % 3]  # B2 -> S
        B1, B2 = self.origin(hb), self.dest(hb)
        r1, r2 = self.rot[B1], self.rot[B2]
        if r1[0] != hb or r1[1] != (h_a ^ 1) or r2[-1] != (hb ^ 1) or r2[-2] != h_c:
            return False
        poly = self.edges[hb >> 1][2]
        seg = np.hypot(*np.diff(poly, axis=0).T)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        target = 0.5 * s[-1]
        j = min(max(int(np.searchsorted(s, target, side="right") - 1), 0), len(seg) - 1)
        f = (target - s[j]) / seg[j] if seg[j] > 0 else 0.0
        Q = poly[j] + f * (poly[j + 1] - poly[j])
        first = np.vstack([poly[: j + 1], Q[None]])  # B1 .. Q
        second = np.vstack([Q[None], poly[j + 1 :]])  # Q .. B2
        # the piece arriving at B1 from the previous split gets the first half
        hp = r1[-1]
        ep = self.edges[hp >> 1]
        ep[2] = np.vstack([ep[2], first[1:]])
        # the piece leaving B2 towards the next split gets the second half
        hn = r2[0]
        en = self.edges[hn >> 1]
        en[2] = np.vstack([second[:-1], en[2]])
        S = self.origin(h_a)
        self.rot[S].remove(h_a)
        self.edges[hb >> 1] = None
        self.edges[h_a >> 1] = None
        moved = r1[2:]
        self.pos[B2] = Q
        self.rot[B2] = r2[:-2] + [h_c] + moved
        self.rot[B1] = []
        for h in moved:
            self._move_end(h, B2)
        for h in self.rot[B2]:
            self._move_end(h, B2)
        self.fixes["triangle: two boundary vertices merged"] += 1
        return True


def graph_from_skeleton(sk: Skeleton) -> CoarseGraph:
    """The planar graph of kept branches, grafts and boundary pieces, with its rotation system."""
    smp = sk.tr.samples
    xy = smp.xy
    tri = sk.tr.tri
    g = CoarseGraph()
    keys: list[list[tuple[float, int]]] = []

    def vertex(*args, **kw) -> int:
        v = g.add_vertex(*args, **kw)
        keys.append([])
        return v

    node_v: dict[int, int] = {}
    for c in sorted(sk.grafts):
        role = "S" if sk.degree[c] >= 3 else ("rung" if c in sk.rungs else "S")
        node_v[c] = vertex(sk.centre[c], role)
    sample_v: dict[int, int] = {}

    def sample_vertex(v: int) -> int:
        if v not in sample_v:
            if smp.curve[v] >= 0:
                role = "curve_end" if smp.curve_end[v] else "curve"
                sample_v[v] = vertex(
                    xy[v], role, v, int(smp.loop[v]), int(smp.cid[v]), int(smp.curve[v]), float(smp.curve_t[v])
                )
            elif smp.loop[v] >= 0:
                why = sk.splits.get(v, set())
                role = "C" if ("C" in why and "B" not in why) else "B"
                if "forced" in why:
                    role = "corner"
                sample_v[v] = vertex(xy[v], role, v, int(smp.loop[v]))
            else:
                sample_v[v] = vertex(xy[v], "pole", v, -1)
        return sample_v[v]

    def fan_key(v: int, t: int) -> float:
        cen = xy[tri[t]].mean(axis=0) - xy[v]
        ang = np.arctan2(cen[1], cen[0])
        if smp.loop[v] >= 0:
            d0 = xy[smp.nxt[v]] - xy[v]
            ang -= np.arctan2(d0[1], d0[0])
        return float(np.mod(ang, 2 * np.pi))

    def connect(u: int, ku: float, v: int, kv: float, poly, kind: str) -> None:
        e = g.add_edge(u, v, poly, kind)
        keys[u].append((ku, 2 * e))
        keys[v].append((kv, 2 * e + 1))

    # grafts
    for c, gl in sorted(sk.grafts.items()):
        verts, edges = sk.polygons[c]
        for j, v in gl:
            w = sample_vertex(v)
            t = edges[j][0]
            connect(node_v[c], 2.0 * j, w, fan_key(v, t), np.array([sk.centre[c], xy[v]]), "graft")
    # kept branches
    for b in sk.graph_branches:
        if b.start not in node_v or b.end not in node_v:
            raise DecompositionError("a kept medial branch ends at a node without grafts")
        h0 = b.exits[0]
        ha = sk.twin[b.exits[-1]]
        ja = sk.polygons[b.start][1].index((int(sk.ex_t[h0]), int(sk.ex_k[h0])))
        jb = sk.polygons[b.end][1].index((int(sk.ex_t[ha]), int(sk.ex_k[ha])))
        connect(node_v[b.start], 2.0 * ja + 1, node_v[b.end], 2.0 * jb + 1, b.polyline, "branch")
    # boundary pieces
    for li, ids in enumerate(smp.loops):
        pos = sorted(int(np.searchsorted(ids, v)) for v in sk.splits if smp.loop[v] == li)
        if len(pos) < (2 if li >= smp.n_loops else 3):
            raise DecompositionError(f"loop {li}: only {len(pos)} split(s); the boundary would collapse")
        nl = len(ids)
        for i, p in enumerate(pos):
            q = pos[(i + 1) % len(pos)]
            idx = ids[np.arange(p, p + ((q - p) % nl or nl) + 1) % nl]
            a, b = sample_vertex(int(ids[p])), sample_vertex(int(ids[q]))
            connect(a, -1.0, b, 100.0, xy[idx], "boundary")
    for v, kl in enumerate(keys):
        kl.sort()
        g.rot[v] = [h for _, h in kl]
    return g


def _cut_quads_at_poles(g: CoarseGraph, faces: list[list[int]]):
    """Vertex cycles and poles; a quad holding a point feature is split from it into two."""
    out, poles, extra = [], [], []
    for cyc in faces:
        vs = [g.origin(h) for h in cyc]
        pv = [i for i, v in enumerate(vs) if g.is_pole(v)]
        if len(vs) == 3:
            pv = pv or [i for i, v in enumerate(vs) if g.is_curve_end(v)]
            out.append(vs)
            poles.append(vs[pv[0]] if pv else None)
        elif len(vs) == 4 and pv:
            i = pv[0]
            p, a, b, c = vs[i], vs[(i + 1) % 4], vs[(i + 2) % 4], vs[(i + 3) % 4]
            out += [[p, a, b], [p, b, c]]
            poles += [p, p]
            extra.append((p, b))
            g.fixes["quad at a point feature split into two pseudo-quads"] += 1
        else:
            out.append(vs)
            poles.append(None)
    return out, poles, extra


def extract_mesh(g: CoarseGraph, spacing: float, max_fixes: int = 200) -> QuadMesh:  # noqa: C901 - over the limit; to split (docs/architecture.md)
    """Trace the faces, apply the triangle guards, and build the `QuadMesh` (plane coordinates)."""
    for _ in range(max_fixes):
        faces = g.trace()
        todo = None
        for cyc in faces:
            if len(cyc) == 3:
                vs = [g.origin(h) for h in cyc]
                if any(g.is_pole(v) or g.is_curve_end(v) for v in vs):
                    continue
                nb = sum(g.is_boundary_vertex(v) for v in vs)
                if any(g.curve[v] >= 0 for v in vs):
                    where = np.mean([g.pos[v] for v in vs], axis=0)
                    raise DecompositionError(
                        f"a triangular patch at curve {max(g.curve[v] for v in vs)} near "
                        f"({where[0]:.4g}, {where[1]:.4g}); try another spacing"
                    )
                todo = (cyc, nb)
                break
        if todo is None:
            break
        cyc, nb = todo
        if nb == 1:
            g.duplicate_boundary_vertex(cyc, spacing)
        elif nb == 2 and g.merge_boundary_pair(cyc):
            pass
        else:
            vs = [g.origin(h) for h in cyc]
            where = np.mean([g.pos[v] for v in vs], axis=0)
            raise DecompositionError(
                f"a triangular patch with {nb} boundary vertices near ({where[0]:.4g}, {where[1]:.4g}) "
                "cannot be fixed; try another spacing"
            )
    else:
        raise DecompositionError("too many triangle fixes")
    cycles, poles, extra = _cut_quads_at_poles(g, faces)
    # curve features: weld the two copies of every slit vertex back into one (by identity)
    wm = g.weld_map()
    cycles = [[wm[v] for v in vs] for vs in cycles]
    poles = [None if p is None else wm[p] for p in poles]
    extra = [(wm[p], wm[b]) for p, b in extra]
    _poles_at_curve_ends(g, cycles, poles, extra)
    for vs in cycles:
        if len(vs) != 4 and not (len(vs) == 3):
            where = np.mean([g.pos[v] for v in vs], axis=0)
            raise DecompositionError(
                f"a patch with {len(vs)} sides near ({where[0]:.4g}, {where[1]:.4g}); "
                "try another spacing"
            )
        if len(set(vs)) != len(vs):
            raise DecompositionError("a patch visits a vertex twice; try another spacing")
    used = sorted({v for vs in cycles for v in vs})
    key = {v: i for i, v in enumerate(used)}
    verts = {key[v]: (float(g.pos[v][0]), float(g.pos[v][1]), 0.0) for v in used}
    faces_k = [[key[v] for v in vs] for vs in cycles]
    pole_map = {i: key[p] for i, p in enumerate(poles) if p is not None}
    pairs = Counter()
    welded = Counter()
    for ed in g.edges:
        if ed is not None:
            pr = frozenset((wm[ed[0]], wm[ed[1]]))
            pairs[pr] += 1
            if wm[ed[0]] != ed[0] or wm[ed[1]] != ed[1] or _on_slit(g, ed):
                welded[pr] += 1
    # a slit edge comes twice (one per side) and is welded into one
    dup = [tuple(sorted(p)) for p, n in pairs.items() if (n > 1 and not (n == 2 and welded[p] >= 1)) or len(p) == 1]
    if dup:
        u, v = dup[0][0], dup[0][-1]
        raise DecompositionError(
            f"two coarse edges join the same vertices near ({g.pos[u][0]:.4g}, {g.pos[u][1]:.4g}) and "
            f"({g.pos[v][0]:.4g}, {g.pos[v][1]:.4g}); try another spacing"
        )
    features = [key[v] for v in used if g.role[v] in ("pole", "corner") or g.curve[v] >= 0]
    try:
        mesh = QuadMesh.from_vertices_and_faces(verts, faces_k, poles=pole_map, features=features)
    except MeshError as exc:
        raise DecompositionError(f"the extracted patches do not form a valid mesh: {exc}") from None
    for v in used:
        mesh.vertex[key[v]]["role"] = g.role[v]
        if g.curve[v] >= 0:
            mesh.vertex[key[v]][FEATURE_CURVE] = g.curve[v]
    polylines = {}
    for ed in g.edges:
        if ed is None:
            continue
        u, v, poly = key[wm[ed[0]]], key[wm[ed[1]]], ed[2]
        if u > v:
            u, v, poly = v, u, poly[::-1]
        polylines.setdefault(f"{u}-{v}", [[float(a), float(b)] for a, b in poly])
    for p, b in extra:
        u, v = sorted((key[p], key[b]))
        polylines[f"{u}-{v}"] = [list(map(float, g.pos[w])) for w in ((p, b) if key[p] == u else (b, p))]
    mesh.attributes[EDGE_POLYLINES] = polylines
    mesh.attributes[DECOMPOSITION_FIXES] = dict(g.fixes)
    curves: dict[int, list] = {}
    for v in used:
        if g.curve[v] >= 0:
            curves.setdefault(g.curve[v], []).append((g.curve_t[v], key[v]))
    if curves:
        mesh.attributes[FEATURE_CURVES] = {str(c): [k for _, k in sorted(vs)] for c, vs in sorted(curves.items())}
    return mesh


def _poles_at_curve_ends(g: CoarseGraph, cycles: list, poles: list, extra: list) -> None:
    """A free curve end is a pole (docs/algorithms.md §4.6: "feature polyline extremities are poles too").

    The triangles at it are already pseudo-quads with their pole there (the paper-era
    convention). An end that no triangle reaches (a rung grafted it: two quads around a 2-valent
    vertex once welded) has its quads split from it into pseudo-quads (the 2019+ rule for point
    features), so it is a full pole of 4 pseudo-quads. In place, on welded vertex cycles.
    """
    ends = sorted({v for vs in cycles for v in vs if g.is_curve_end(v)})
    for t in ends:
        if any(p == t for p in poles):
            continue
        for i in range(len(cycles)):
            vs = cycles[i]
            if len(vs) != 4 or t not in vs or poles[i] is not None:
                continue
            j = vs.index(t)
            a, b, c = vs[(j + 1) % 4], vs[(j + 2) % 4], vs[(j + 3) % 4]
            cycles[i] = [t, a, b]
            poles[i] = t
            cycles.append([t, b, c])
            poles.append(t)
            extra.append((t, b))
            g.fixes["quad at a curve end split into two pseudo-quads"] += 1


def _on_slit(g: CoarseGraph, ed) -> bool:
    return ed[3] == "boundary" and g.curve[ed[0]] >= 0 and g.curve[ed[1]] >= 0
