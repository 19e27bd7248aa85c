"""Strip addition along a polyedge (the authors' later strip grammar, strip-grammar.md §2).

Adding a strip along a polyedge ``P = (p0, ..., pn)`` cuts the mesh open along P and glues a new
strip of quads into the cut: every vertex of P splits, and one new quad fills the gap along each
polyedge edge. Together with strip deletion (rule J) it links any two quad-mesh topologies of the
same surface.

The construction, per polyedge vertex v
----------------------------------------
* Each *pass* of P through v cuts the fan of faces round v at its two edge-ends (the edge it
  arrives by and the edge it leaves by). At an open end on the boundary the boundary gap is the
  second cut. The cuts divide the faces round v into *sectors*; each sector becomes one copy of v
  (the largest sector keeps the key v, so survivors keep their keys).
* A new quad ``(R_i, R_i+1, L_i+1, L_i)`` is added along each polyedge edge ``p_i -> p_i+1``:
  R on the right of the direction of travel, L on its left.
* Where P passes several times through v the copies are joined as the passes demand:

  - a **U-turn** ``(..., u, v, u, ...)`` traverses the edge u-v twice; the two new quads lie side
    by side and the sector between them is empty, so the tip v gets an interior 2-valent copy (a
    doublet), as in the authors' code; the turn side is chosen so that the passes do not cross;
  - a pass whose two cuts are next to each other round v **folds**: the sectors on its outer sides
    merge into one copy (this is how a U-turn continues at its base);
  - two passes whose cuts interleave **cross**: a new quad fills the crossing, so the new strip
    crosses itself there (the authors' self-crossing, one copy more and one quad more);
  - anything else (three passes crossing at one vertex, a fold that would pinch a vertex) is
    refused with the reason.
* An open polyedge ending at a **pole** does not split the pole: its last quad degenerates to a
  pseudo-quad with that pole (the strip ends at the pole, the authors' pseudo-quad convention).

Counts for a polyedge with n vertex occurrences (no crossing): open ``+n V, +(2n-1) E, +(n-1) F``;
closed ``+n V, +2n E, +n F``; chi and the number of boundary loops never change.

Everything happens inside the mesh's transaction: a refusal leaves the mesh exactly as it was.

Examples
--------
>>> from topofind.engine.examples import grid
>>> m = grid(4, 4)
>>> added = add_strip(m, [6, 7, 8, 13, 18, 17, 16, 11, 6])   # a closed square loop
>>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
(33, 56, 24)
>>> added.closed, len(added.rungs)
(True, 8)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from topofind.errors import RewriteError

from .mesh import QuadMesh
from .validity import vertex_problem

__all__ = ["PolyedgeError", "StripAdditionError", "StripAddition", "check_polyedge", "add_strip"]


class PolyedgeError(RewriteError):
    """A polyedge that cannot carry a strip (keys not adjacent, repeated edge, ends inside, ...)."""


class StripAdditionError(RewriteError):
    """A valid polyedge whose strip would break the mesh (a pinch, three passes crossing, ...)."""


@dataclass(frozen=True)
class StripAddition:
    """What `add_strip` did.

    Attributes
    ----------
    polyedge : tuple of int
        The polyedge as given.
    closed : bool
    rungs : tuple of (int, int)
        The new strip's rungs ``(R_i, L_i)``, one per vertex occurrence (the right and the left
        copy), in polyedge order; at a pole end the rung is ``(p, p)``.
    copies : dict
        Old vertex key -> the keys of its copies (the first is the one that kept the key).
    new_faces : tuple of int
        The keys of the new faces (the strip's quads, then crossing quads).
    """

    polyedge: tuple[int, ...]
    closed: bool
    rungs: tuple[tuple[int, int], ...]
    copies: dict
    new_faces: tuple[int, ...]


# ---------------------------------------------------------------------------- validation


def check_polyedge(mesh: QuadMesh, polyedge) -> bool:
    """Check that a polyedge can carry a strip; return whether it is closed.

    Raises
    ------
    PolyedgeError
        Naming the keys at fault: unknown keys, consecutive keys that are not adjacent, an edge
        used twice (other than an immediate U-turn ``u, v, u``), an open polyedge with an end that
        is neither on the boundary nor a pole, a closed polyedge with fewer than 3 vertices.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> check_polyedge(grid(2, 2), [1, 4, 7])
    False
    >>> check_polyedge(grid(2, 2), [0, 1, 4])
    Traceback (most recent call last):
    ...
    topofind.engine.addition.PolyedgeError: polyedge (0,1,4): it is open and its end 4 is inside the mesh and not a pole; an open polyedge runs from boundary to boundary (or to a pole)
    """
    p = [int(k) for k in polyedge]
    name = f"polyedge ({','.join(map(str, p))})"
    if len(p) < 2:
        raise PolyedgeError(f"{name}: a polyedge needs at least 2 vertices")
    for k in p:
        if k not in mesh.vertex:
            raise PolyedgeError(f"{name}: vertex {k} is not in the mesh")
    for a, b in zip(p, p[1:]):
        if a == b or not mesh.has_edge(a, b):
            raise PolyedgeError(f"{name}: {a} and {b} are consecutive but not adjacent")
    closed = len(p) > 2 and p[0] == p[-1]
    edges = list(zip(p, p[1:]))
    seen: dict[frozenset, int] = {}
    for i, (a, b) in enumerate(edges):
        e = frozenset((a, b))
        if e in seen:
            j = seen[e]
            n_edges = len(edges)
            uturn = (j == i - 1) or (closed and j == 0 and i == n_edges - 1)
            if not uturn or edges[j] == (a, b):
                raise PolyedgeError(f"{name}: the edge {a}-{b} is used twice (only an immediate U-turn u, v, u may retrace an edge)")
            seen[e] = -10  # a third use is refused by the check above
        else:
            seen[e] = i
    if closed:
        if len(set(p)) < 3:
            raise PolyedgeError(f"{name}: a closed polyedge needs at least 3 distinct vertices")
        return True
    if p[0] == p[-1]:
        raise PolyedgeError(f"{name}: it retraces itself; a closed polyedge needs at least 3 distinct vertices")
    for end in (p[0], p[-1]):
        if not (mesh.is_boundary_vertex(end) or mesh.is_pole(end)):
            raise PolyedgeError(
                f"{name}: it is open and its end {end} is inside the mesh and not a pole; an open "
                f"polyedge runs from boundary to boundary (or to a pole)"
            )
    return False


# ---------------------------------------------------------------------------- rotation


def _rotation(mesh: QuadMesh, v: int) -> list[int]:
    """The neighbours of v counter-clockwise, starting just after the boundary gap if any.

    The face between neighbours k and k+1 is the face left of v -> rot[k].
    """
    he = mesh.halfedge
    nbrs = he[v]
    start = next((w for w in nbrs if he[w][v] is None), None)
    if start is None:
        start = min(nbrs)
    rot = [start]
    w = start
    while True:
        f = nbrs[w]
        if f is None:
            break
        cyc = mesh.face[f]
        w = cyc[cyc.index(v) - 1]
        if w == start:
            break
        rot.append(w)
        if len(rot) > len(nbrs):  # pragma: no cover - only on a non-manifold vertex
            raise StripAdditionError(f"vertex {v} is not manifold")
    if len(rot) != len(nbrs):
        raise StripAdditionError(f"vertex {v} is not manifold: its faces form more than one fan")
    return rot


@dataclass
class _Cut:
    slot: int  # 2k for the edge to rot[k]; the gap slot for an open end
    sub: int  # order among cuts on the same slot
    band: int | None  # the polyedge edge (band) attached, None for a gap cut
    strand: int  # the pass it belongs to
    end: int  # 0: the band leaves v here, 1: it arrives


# ---------------------------------------------------------------------------- the vertex split


def _split_plan(mesh, v, passes, bands, order):
    """Sectors of v for its passes; return (sector faces, sector classes, cut index per (band, end),
    crossing quads as sector-class tuples).

    ``passes``: list of (in_band or None, out_band or None) for each occurrence of v; a None is an
    open end (the boundary gap). ``order``: (band, end) -> sub-order for cuts sharing a slot.
    """
    rot = _rotation(mesh, v)
    d = len(rot)
    slot_of = {w: 2 * k for k, w in enumerate(rot)}
    gap_slot = 2 * d - 1 if mesh.halfedge[v][rot[-1]] is None else None
    cuts: list[_Cut] = []
    for s, (bin_, bout) in enumerate(passes):
        for band, end in ((bin_, 1), (bout, 0)):
            if band is None:
                if gap_slot is None:  # pragma: no cover - check_polyedge refuses interior ends
                    raise StripAdditionError(f"vertex {v}: an open end inside the mesh")
                cuts.append(_Cut(gap_slot, 0, None, s, end))
            else:
                a, b = bands[band]
                other = b if end == 0 else a
                cuts.append(_Cut(slot_of[other], order.get((band, end), 0), band, s, end))
    cuts.sort(key=lambda c: (c.slot, c.sub))
    m = len(cuts)
    he = mesh.halfedge
    # sector j lies between cut j-1 and cut j (counter-clockwise)
    sector_faces: list[list[int]] = []
    for j in range(m):
        a, b = cuts[j - 1].slot, cuts[j].slot
        if j == 0:
            span = (b - a) % (2 * d) or 2 * d
        else:
            span = b - a
        faces = []
        for t in range(a + 1, a + span):
            t %= 2 * d
            if t % 2 == 1:
                f = he[v][rot[t // 2]]
                if f is not None:
                    faces.append(f)
        sector_faces.append(faces)
    parent = list(range(m))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    live = list(range(m))
    crossings = []
    while live:
        n = len(live)
        folded = False
        for k in range(n):
            c0, c1 = live[k], live[(k + 1) % n]
            if cuts[c0].strand == cuts[c1].strand:
                parent[find(c0)] = find((c1 + 1) % m)  # before(c0) ~ after(c1)
                live = [c for c in live if c not in (c0, c1)]
                folded = True
                break
        if folded:
            continue
        if n == 4 and all(cuts[c].band is not None for c in live):
            crossings.append(tuple(live))
            live = []
            continue
        raise StripAdditionError(
            f"the polyedge passes {len(passes)} times through vertex {v} and {n // 2} of the passes cross there; "
            f"at most two passes may cross at one vertex"
        )
    return sector_faces, find, cuts, None, crossings


# ---------------------------------------------------------------------------- add_strip


def add_strip(mesh: QuadMesh, polyedge) -> StripAddition:
    """Add a strip along a polyedge, in place.

    Parameters
    ----------
    mesh : QuadMesh
    polyedge : sequence of int
        Adjacent vertex keys; ``p0 == pn`` for a closed polyedge. An open one runs from boundary
        to boundary (or to poles).

    Returns
    -------
    StripAddition

    Raises
    ------
    PolyedgeError
        If the polyedge is not valid (see `check_polyedge`); nothing has changed.
    StripAdditionError
        If the strip would break the mesh; nothing has changed (the transaction is rolled back).

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> m = grid(4, 4)
    >>> r = add_strip(m, [10, 11, 12, 17, 22])          # a kinked open polyedge
    >>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
    (30, 49, 20)
    >>> sorted(m.valence(k) for k in r.copies[12])
    [3, 5]
    """
    p = [int(k) for k in polyedge]
    closed = check_polyedge(mesh, p)
    seq = p[:-1] if closed else p
    n = len(seq)
    n_bands = n if closed else n - 1
    bands = [(seq[i], seq[(i + 1) % n]) for i in range(n_bands)]
    # passes: occurrence i of vertex seq[i] has (in band, out band)
    occ: dict[int, list[int]] = {}
    for i, v in enumerate(seq):
        occ.setdefault(v, []).append(i)

    def pass_of(i):
        bin_ = (i - 1) % n if closed or i > 0 else None
        bout = i if closed or i < n - 1 else None
        return (bin_, bout)

    pole_ends = set()
    if not closed:
        for i in (0, n - 1):
            if mesh.is_pole(seq[i]) and not mesh.is_boundary_vertex(seq[i]):
                pole_ends.add(i)
        for i in pole_ends:
            if len(occ[seq[i]]) > 1:
                raise StripAdditionError(f"polyedge: it ends at pole {seq[i]} and also passes through it")
    uturns = [i for i in range(n_bands) if bands[i] == bands[(i + 1) % n_bands][::-1] and (closed or i + 1 < n_bands)]
    if len(uturns) > 8:
        raise StripAdditionError(f"the polyedge has {len(uturns)} U-turns; at most 8 are supported")
    errors = []
    best = None
    for sides in itertools.product((1, -1), repeat=len(uturns)):
        try:
            plans = _plan_all(mesh, seq, occ, pass_of, bands, uturns, sides, pole_ends)
        except StripAdditionError as exc:
            errors.append(exc)
            continue
        n_cross = sum(len(pl[4]) for pl in plans.values())
        if best is None or n_cross < best[0]:
            best = (n_cross, plans)
        if n_cross == 0:
            break
    if best is None:
        raise errors[0]
    with mesh.transaction():
        return _build(mesh, p, closed, seq, bands, occ, pass_of, best[1], pole_ends)


def _plan_all(mesh, seq, occ, pass_of, bands, uturns, sides, pole_ends):
    order: dict[int, dict] = {}
    n_bands = len(bands)
    for i, side in zip(uturns, sides):
        j = (i + 1) % n_bands
        base, tip = bands[i]
        # side 1: band j lies left of band i (travelling base -> tip)
        order.setdefault(base, {})[(i, 0)] = 0 if side == 1 else 1
        order[base][(j, 1)] = 1 if side == 1 else 0
        order.setdefault(tip, {})[(j, 0)] = 0 if side == 1 else 1
        order[tip][(i, 1)] = 1 if side == 1 else 0
    plans = {}
    for v, idx in occ.items():
        if any(i in pole_ends for i in idx):
            continue
        passes = [pass_of(i) for i in idx]
        plans[v] = _split_plan(mesh, v, passes, bands, order.get(v, {}))
    return plans


def _build(mesh, p, closed, seq, bands, occ, pass_of, plans, pole_ends):
    euler = mesh.euler()
    face_map: dict[int, dict[int, int]] = {}  # face -> {old vertex: copy}
    copy_of: dict[int, dict[int, int]] = {}  # vertex -> {sector class: copy key}
    copies: dict[int, list[int]] = {}
    for v, (sector_faces, find, cuts, _, _) in plans.items():
        classes: dict[int, list[int]] = {}
        for j, faces in enumerate(sector_faces):
            classes.setdefault(find(j), []).extend(faces)
        keeper = max(classes, key=lambda c: (len(classes[c]), -c))
        pos = mesh.xyz(v)
        keys = {}
        for c in sorted(classes, key=lambda c: (c != keeper, c)):
            if c == keeper:
                keys[c] = v
            else:
                keys[c] = mesh.add_vertex(_toward(mesh, pos, classes[c]))
            for f in classes[c]:
                face_map.setdefault(f, {})[v] = keys[c]
        copy_of[v] = keys
        copies[v] = [keys[c] for c in sorted(classes, key=lambda c: (c != keeper, c))]
    # re-attach the old faces to the copies (same keys, poles follow their vertex)
    rewritten = []
    for f, sub in face_map.items():
        if any(sub[x] != x for x in sub):
            rewritten.append((f, [sub.get(x, x) for x in mesh.face[f]], mesh.face_pole.get(f)))
    for f, _, _ in rewritten:
        mesh.delete_face(f)
    for f, cycle, pole in rewritten:
        mesh.add_face(cycle, key=f, pole=face_map[f].get(pole, pole) if pole is not None else None)
    for v, keys in copy_of.items():
        if v in mesh.vertex and v not in keys.values():  # pragma: no cover - the keeper keeps v
            mesh.delete_vertex(v)

    rungs = []
    n = len(seq)
    for i in range(n):
        bin_, bout = pass_of(i)
        rungs.append(_rung(plans, copy_of, seq, i, bin_, bout, pole_ends))
    new_faces = []
    for b in range(len(bands)):
        i, j = b, (b + 1) % n
        r0, l0 = _end_copies(plans, copy_of, seq, i, b, 0, pole_ends)
        r1, l1 = _end_copies(plans, copy_of, seq, j, b, 1, pole_ends)
        if r0 == l0:
            new_faces.append(mesh.add_face([r0, r1, l1], pole=r0))
        elif r1 == l1:
            new_faces.append(mesh.add_face([r0, r1, l0], pole=r1))
        else:
            new_faces.append(mesh.add_face([r0, r1, l1, l0]))
    for v, (_, find, cuts, _, crossings) in plans.items():
        for quad in crossings:
            new_faces.append(mesh.add_face([copy_of[v][find(c)] for c in quad]))
    _check_result(mesh, p, copies, new_faces, euler)
    return StripAddition(tuple(p), closed, tuple(rungs), {v: tuple(k) for v, k in copies.items()}, tuple(new_faces))


def _end_copies(plans, copy_of, seq, i, band, end, pole_ends):
    """(R, L) copies of occurrence i at the given end of a band (end 0: the band leaves it)."""
    v = seq[i]
    if i in pole_ends:
        return (v, v)
    _, find, cuts, _, _ = plans[v]
    m = len(cuts)
    keys = copy_of[v]
    for k, c in enumerate(cuts):
        if c.band == band and c.end == end:
            if end == 0:
                return (keys[find(k)], keys[find((k + 1) % m)])
            return (keys[find((k + 1) % m)], keys[find(k)])
    raise AssertionError(f"no cut of band {band} at vertex {v}")  # pragma: no cover


def _rung(plans, copy_of, seq, i, bin_, bout, pole_ends):
    if bout is not None:
        return _end_copies(plans, copy_of, seq, i, bout, 0, pole_ends)
    return _end_copies(plans, copy_of, seq, i, bin_, 1, pole_ends)


def _toward(mesh, pos, faces):
    """A copy's position: a quarter of the way from the old vertex to its sector's face centres."""
    if not faces:
        return pos
    cx = cy = cz = 0.0
    for f in faces:
        cyc = mesh.face[f]
        for k in cyc:
            x, y, z = mesh.xyz(k)
            cx += x / len(cyc)
            cy += y / len(cyc)
            cz += z / len(cyc)
    k = len(faces)
    return (pos[0] + 0.25 * (cx / k - pos[0]), pos[1] + 0.25 * (cy / k - pos[1]), pos[2] + 0.25 * (cz / k - pos[2]))


def _check_result(mesh, p, copies, new_faces, euler):
    """Local checks only (O(polyedge)): every touched vertex manifold, chi unchanged. The band is
    glued all along the cut, so no boundary loop appears or vanishes (the property tests check
    the boundary count)."""
    touched = set()
    for ks in copies.values():
        touched.update(ks)
    for f in new_faces:
        touched.update(mesh.face[f])
    name = f"polyedge ({','.join(map(str, p))})"
    for x in sorted(touched):
        problem = vertex_problem(mesh, x)
        if problem:
            raise StripAdditionError(f"adding a strip along {name} would break the mesh: {problem[1]}")
    if mesh.euler() != euler:
        raise StripAdditionError(f"adding a strip along {name} would change chi from {euler} to {mesh.euler()}")


def straight_polyedges(mesh: QuadMesh) -> list[tuple[int, ...]]:
    """The straight polyedges that can carry a strip: open ones from boundary to boundary through
    regular vertices (boundary edges excluded), and closed straight loops, each once.

    These are the sites a site-less ``S`` step ranges over.

    Examples
    --------
    >>> from topofind.engine.examples import grid
    >>> len(straight_polyedges(grid(3, 3)))   # the 2 + 2 inner grid lines
    4
    """
    from .strips import polyedge

    seen: set[frozenset] = set()
    out = []
    for u in sorted(mesh.halfedge):
        for v in sorted(mesh.halfedge[u]):
            if mesh.is_boundary_edge(u, v):
                continue
            start_ok = mesh.is_boundary_vertex(u)
            if not start_ok and (mesh.valence(u) != 4 or mesh.is_pole(u)):
                continue
            p = polyedge(mesh, u, v)
            closed = len(p) > 2 and p[0] == p[-1]
            if not closed and not (start_ok and mesh.is_boundary_vertex(p[-1])):
                continue
            key = frozenset(frozenset(e) for e in zip(p, p[1:]))
            if key in seen:
                continue
            seen.add(key)
            out.append(tuple(p))
    return out


def random_polyedge(mesh: QuadMesh, rng, max_length: int = 12) -> tuple[int, ...] | None:
    """A random polyedge that can carry a strip: a walk from a boundary vertex that never reuses an
    edge and stops on the boundary (open) or back at its start (closed); None if the walk fails.

    ``rng`` is a `random.Random`. Used by the property tests and by `topofind verify`.
    """
    starts = sorted(v for v in mesh.vertex if mesh.is_boundary_vertex(v))
    interior = sorted(set(mesh.vertex) - set(starts))
    closed = not starts or (interior and rng.random() < 0.3)
    start = rng.choice(interior if closed and interior else starts)
    path = [start]
    used: set[frozenset] = set()
    for _ in range(max_length):
        u = path[-1]
        options = sorted(w for w in mesh.halfedge[u] if frozenset((u, w)) not in used)
        if not options:
            return None
        w = rng.choice(options)
        used.add(frozenset((u, w)))
        path.append(w)
        if w == start and len(path) > 3:
            return tuple(path)
        if w == start:
            return None
        if not closed and mesh.is_boundary_vertex(w) and len(path) > 1:
            return tuple(path)
    return None
