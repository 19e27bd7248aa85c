"""Global propagation: restore quad validity after local rewrites (docs/algorithms.md §2).

A local rule puts vertices on the sides of the faces it rewrites and inserts them into the
neighbouring faces, which become n-gons whose extra vertices are *hanging* (`QuadMesh.hanging`).
Propagation re-grids every such face from its four corners (three and the doubled pole for a
pseudo-quad) as a discrete Coons patch:

* opposite sides must carry equal numbers of points, or one of them must be unsplit;
* an unsplit side opposite a split one is densified, and its new points are pushed into the face
  across it, which is re-gridded in turn; the front so travels along its strip;
* a front stops at a boundary, when it meets a face whose opposite side already carries the same
  count (a closed strip coming round, or two fronts meeting), or at a pole: a pseudo-quad whose
  side opposite the pole is split becomes a fan of pseudo-quads converging at the pole.

Unequal counts (3 points against 4, say) are a failure: `PropagationError`, and the caller's
transaction rolls the whole rewrite back. Matching of side points is topological (by key).
"""

from __future__ import annotations

from collections import deque
from typing import Iterable

from topofind.errors import RewriteError

from .attributes import XYZ
from .mesh import QuadMesh

__all__ = ["PropagationError", "propagate", "split_edge"]


class PropagationError(RewriteError):
    """The propagation cannot restore a valid quad mesh; the message says which face and why."""


def propagate(mesh: QuadMesh, faces: Iterable[int]) -> int:
    """Re-grid every face with hanging vertices, starting from ``faces``, until none is left.

    Returns the number of faces re-gridded. Raises `PropagationError` on failure, leaving the
    mesh half-propagated: call it inside `QuadMesh.transaction` so the failure rolls back.
    """
    work = deque(sorted(set(faces)))
    queued = set(work)
    steps = 0
    # A valid propagation re-grids each face a bounded number of times (once per front crossing
    # it). A strip that crosses itself can feed its own front forever: stop it with a bound on
    # the re-griddings and on the growth, both fixed from the size at the start.
    step_limit = 8 * (mesh.number_of_faces() + 16)
    vertex_limit = 8 * (mesh.number_of_vertices() + 64)
    while work:
        f = work.popleft()
        queued.discard(f)
        if f not in mesh.face or not mesh.hanging.get(f):
            continue
        steps += 1
        if steps > step_limit or len(mesh.vertex) > vertex_limit:
            raise PropagationError(
                f"the propagation does not settle (stopped after {steps - 1} re-griddings at face {f}): "
                f"a strip crosses itself and feeds its own front"
            )
        for g in _regrid_face(mesh, f):
            if g not in queued:
                queued.add(g)
                work.append(g)
    return steps


def split_edge(mesh: QuadMesh, u: int, v: int, t: float = 0.5) -> int:
    """Insert a new vertex on edge u-v into both faces (hanging); return its key.

    Propagating the two faces afterwards splits the whole strip that crosses u-v in two: the
    built-in ``split strip`` action (strip subdivision, rule K without a face).
    """
    pu, pv = mesh.xyz(u), mesh.xyz(v)
    x = mesh.add_vertex(tuple(a + t * (b - a) for a, b in zip(pu, pv)))
    for a, b, seq in ((u, v, [x]), (v, u, [x])):
        f = mesh.halfedge[a][b]
        if f is not None:
            mesh.insert_on_side(f, a, b, seq)
    return x


def _sides(mesh: QuadMesh, f: int) -> tuple[list[list[int]], int | None]:
    """The four sides of face f between its corners, as inclusive point lists.

    For a pseudo-quad the sides are pole->x, x->y, y->pole and the degenerate side [pole, pole].
    """
    cycle = mesh.face[f]
    hanging = mesh.hanging.get(f, ())
    pole = mesh.face_pole.get(f)
    n = len(cycle)
    corner_idx = [i for i, v in enumerate(cycle) if v not in hanging]
    expected = 3 if pole is not None else 4
    if len(corner_idx) != expected:
        raise PropagationError(
            f"face {f} has {len(corner_idx)} corners where {expected} are needed "
            f"(a front re-entered faces of the rewrite, or rules were stacked on one face)"
        )
    if pole is not None:
        if pole in hanging:
            raise PropagationError(f"pseudo-quad {f}: its pole {pole} is a hanging vertex")
        k = cycle.index(pole)
        corner_idx = sorted(corner_idx, key=lambda i: (i - k) % n)
    sides = []
    m = len(corner_idx)
    for j in range(m):
        i0, i1 = corner_idx[j], corner_idx[(j + 1) % m]
        length = (i1 - i0) % n or n
        sides.append([cycle[(i0 + t) % n] for t in range(length + 1)])
    if pole is not None:
        sides.append([pole, pole])
    return sides, pole


def _lerp(p, q, t):
    return (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2]))


def _regrid_face(mesh: QuadMesh, f: int) -> list[int]:
    """Replace face f by its Coons grid; return the faces that received new hanging vertices."""
    cycle = mesh.face[f]
    if len(cycle) == 5 and f not in mesh.face_pole:
        hanging = mesh.hanging[f]  # propagate re-grids only faces with hanging vertices
        if len(hanging) == 1:
            (x,) = hanging
            return _split_quad(mesh, f, cycle, cycle.index(x))
    return _coons_regrid(mesh, f)


def _coons_regrid(mesh: QuadMesh, f: int) -> list[int]:
    """The general case of `_regrid_face`: any counts of hanging vertices, pseudo-quads."""
    sides, pole = _sides(mesh, f)
    touched = []
    for a, b in ((0, 2), (1, 3)):
        la, lb = len(sides[a]), len(sides[b])
        if la == lb:
            continue
        if la != 2 and lb != 2:
            raise PropagationError(
                f"face {f}: opposite sides carry {la - 2} and {lb - 2} inserted points; "
                f"the strip cannot absorb the difference (apply compensating rules together)"
            )
        short, long_len = (a, lb) if la == 2 else (b, la)
        side = sides[short]
        s, e = side[0], side[-1]
        if s == e:  # the degenerate side at a pole: repeat the pole, no new vertex
            sides[short] = [s] * long_len
            continue
        ps, pe = mesh.xyz(s), mesh.xyz(e)
        new = [mesh._add_point(_lerp(ps, pe, k / (long_len - 1))) for k in range(1, long_len - 1)]
        sides[short] = [s, *new, e]
        g = mesh.halfedge[e][s]
        if g is not None:
            mesh.insert_on_side(g, e, s, new[::-1])
            touched.append(g)
    s1, s2, s3, s4 = sides
    n, m = len(s1), len(s2)
    # lattice P[i][j]: i along s1 (0..n-1), j from s1 towards s3 (0..m-1)
    P = [[None] * m for _ in range(n)]
    for i in range(n):
        P[i][0] = s1[i]
        P[i][m - 1] = s3[n - 1 - i]
    for j in range(m):
        P[n - 1][j] = s2[j]
        P[0][j] = s4[m - 1 - j]
    if n > 2 and m > 2:
        xyz = mesh.xyz
        c00, c10, c11, c01 = xyz(P[0][0]), xyz(P[n - 1][0]), xyz(P[n - 1][m - 1]), xyz(P[0][m - 1])
        for i in range(1, n - 1):
            s = i / (n - 1)
            bottom, top = xyz(P[i][0]), xyz(P[i][m - 1])
            for j in range(1, m - 1):
                t = j / (m - 1)
                left, right = xyz(P[0][j]), xyz(P[n - 1][j])
                pt = tuple(
                    (1 - t) * bottom[k] + t * top[k] + (1 - s) * left[k] + s * right[k]
                    - ((1 - s) * (1 - t) * c00[k] + s * (1 - t) * c10[k] + s * t * c11[k] + (1 - s) * t * c01[k])
                    for k in range(3)
                )
                P[i][j] = mesh._add_point(pt)
    mesh.delete_face(f)
    for i in range(n - 1):
        for j in range(m - 1):
            cell = [P[i][j], P[i + 1][j], P[i + 1][j + 1], P[i][j + 1]]
            if pole is not None and i == 0:  # the row at the degenerate side: a pseudo-quad
                mesh.add_face([pole, P[1][j], P[1][j + 1]], pole=pole)
            else:
                mesh.add_face(cell)
    return touched


def _split_quad(mesh: QuadMesh, f: int, cycle: list[int], h: int) -> list[int]:
    """`_regrid_face` of a quad with one hanging vertex (cycle index ``h``): two quads.

    The front's usual step, nine in ten of the re-griddings of a strip addition, so it skips the
    lattice. It makes the same vertex, the same faces and the same cycles, in the same order, as
    the general case (a test compares the two).
    """
    # the corners in cycle order from the general case's first corner; side j runs c[j] -> c[j+1]
    c = cycle[:h] + cycle[h + 1 :]
    j = h - 1 if h else 3  # the long side: it starts at the corner before the hanging vertex
    mid = cycle[h]
    s, e = c[(j + 2) % 4], c[(j + 3) % 4]  # the opposite side, s -> e
    c0, c1, c2, c3 = c
    x = mesh._next_vertex  # the key add_vertex gives the new vertex on s -> e
    if j == 0:  # s1 = [c0, mid, c1], s3 = [c2, x, c3]
        cells = ((c0, mid, x, c3), (mid, c1, c2, x))
    elif j == 2:  # s3 = [c2, mid, c3], s1 = [c0, x, c1]
        cells = ((c0, x, mid, c3), (x, c1, c2, mid))
    elif j == 1:  # s2 = [c1, mid, c2], s4 = [c3, x, c0]
        cells = ((c0, c1, mid, x), (x, mid, c2, c3))
    else:  # s4 = [c3, mid, c0], s2 = [c1, x, c2]
        cells = ((c0, c1, x, mid), (mid, x, c2, c3))
    if mesh._journal is not None:  # in a transaction: the journalled primitives
        return _split_quad_journalled(mesh, f, s, e, cells)
    return _split_quad_raw(mesh, f, s, e, cells)


def _split_quad_journalled(mesh: QuadMesh, f: int, s: int, e: int, cells) -> list[int]:
    x = mesh._add_point(_lerp(mesh.xyz(s), mesh.xyz(e), 0.5))
    touched = []
    g = mesh.halfedge[e][s]
    if g is not None:
        mesh.insert_on_side(g, e, s, [x])
        touched.append(g)
    mesh.delete_face(f)
    for cell in cells:
        mesh.add_face(list(cell))
    return touched


def _split_quad_raw(mesh: QuadMesh, f: int, s: int, e: int, cells) -> list[int]:
    """`_split_quad_journalled` with the primitives' dictionary writes inlined, in their order.

    Enumeration's attempts run on copies, without a journal, and this step is a quarter of their
    time: the primitives' checks cannot fail here (the face and its neighbour are valid quads), and
    the writes are the primitives' own (`QuadMesh.add_vertex`, `insert_on_side`,
    `_delete_face_raw`; then `_add_face_raw` of two quads), in the same order, so the rows' key orders
    are the same (tests/engine/test_propagation.py compares the two).
    """
    he = mesh.halfedge
    vertex = mesh.vertex
    # add_vertex
    x = mesh._next_vertex
    mesh._next_vertex = x + 1
    vertex[x] = {XYZ: _lerp(vertex[s][XYZ], vertex[e][XYZ], 0.5)}
    he[x] = hx = {}
    # insert_on_side(g, e, s, [x]): detach e -> s (f is on the other side), attach e -> x -> s
    he_e = he[e]
    g = he_e[s]
    touched = []
    edges = mesh._n_edges
    if g is not None:
        he_s = he[s]
        he_e[s] = None
        he_e[x] = g
        hx[e] = None
        hx[s] = g
        he_s[x] = None
        edges += 2
        cycle_g = mesh.face[g]
        cycle_g.insert(cycle_g.index(e) + 1, x)
        old = mesh.hanging.get(g)
        hanging = set(old) if old else set()
        hanging.add(x)
        mesh.hanging[g] = hanging
        touched.append(g)
    # _delete_face_raw(f): f has no pole (propagate splits only quads)
    face = mesh.face
    cycle = face.pop(f)
    u = cycle[-1]
    out = he[u]
    for v in cycle:
        back = he[v]
        if back[u] is None:  # no face on the other side: the edge goes
            del out[v]
            del back[u]
            edges -= 1
        else:
            out[v] = None
        u, out = v, back
    if f in mesh.face_pole:  # pragma: no cover - propagate splits only quads
        raise AssertionError(f"face {f} is a pseudo-quad")
    mesh.hanging.pop(f, None)
    mesh._n_edges = edges
    key = mesh._next_face
    for a, b, c, d in cells:
        mesh._add_face_raw(key, [a, b, c, d], None, [he[a], he[b], he[c], he[d]])
        key += 1
    mesh._next_face = key
    return touched
