"""The medial-axis decomposition: domain -> coarse quad mesh (docs/algorithms.md §4, paper §3.1).

>>> from topofind.examples.british_museum import british_museum_domain
>>> dec = decompose(british_museum_domain())
>>> m = dec.mesh
>>> m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()
(20, 32, 12)
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from topofind.engine.attributes import DECOMPOSITION, INVERTED_FACES, NAME
from topofind.engine.mesh import QuadMesh
from topofind.engine.topology import boundary_loops, index_sum

from .domain import Domain
from .extraction import CoarseGraph, extract_mesh, graph_from_skeleton
from .medial_axis import DecompositionError, Skeleton, Triangulation, build_skeleton, triangulate
from .sampling import MAX_SAMPLES, Samples, sample_domain

__all__ = ["Decomposition", "decompose", "DecompositionError"]


@dataclass
class Decomposition:
    """The result of `decompose`, with every intermediate stage (for drawing and inspection)."""

    domain: Domain
    samples: Samples
    triangulation: Triangulation
    skeleton: Skeleton
    graph: CoarseGraph
    mesh: QuadMesh
    surface: object = None
    timings: dict = field(default_factory=dict)

    @property
    def spacing(self) -> float:
        return self.samples.spacing


def decompose(
    domain: Domain,
    spacing: float | None = None,
    surface=None,
    max_samples: int = MAX_SAMPLES,
    cocircular_tol: float | None = None,
) -> Decomposition:
    """Decompose a planar domain into a coarse quad mesh through its medial axis.

    Parameters
    ----------
    domain : Domain
    spacing : float, optional
        Boundary sample spacing (default `Domain.default_spacing`).
    surface : a surface with ``evaluate(xy) -> (n, 3)``, optional
        Vertices get ``surface_xyz`` (the plane point mapped onto it).
    max_samples : refuse spacings needing more boundary samples
    cocircular_tol : distance under which samples count as co-circular (default spacing / 100)

    Raises
    ------
    InputError
        On a bad spacing or a surface that cannot be evaluated; `DecompositionError` (an
        InputError) when no valid coarse mesh comes out.
    """
    t = {}
    t0 = time.perf_counter()
    samples = sample_domain(domain, spacing, max_samples=max_samples)
    t1 = time.perf_counter()
    tr = triangulate(domain, samples, max_samples=max(max_samples, 4 * samples.n))
    t2 = time.perf_counter()
    sk = build_skeleton(tr, cocircular_tol=cocircular_tol)
    t3 = time.perf_counter()
    g = graph_from_skeleton(sk)
    mesh = extract_mesh(g, tr.samples.spacing)
    t4 = time.perf_counter()
    t.update(sampling=t1 - t0, triangulation=t2 - t1, delaunay=tr.delaunay_seconds, skeleton=t3 - t2, extraction=t4 - t3)
    _check(mesh, domain)
    if surface is not None:
        from .surfaces import apply_surface

        apply_surface(mesh, surface)
    t["total"] = time.perf_counter() - t0
    mesh.attributes[DECOMPOSITION] = {
        "spacing": tr.samples.spacing,
        "samples": int(tr.samples.n),
        "triangles": int(len(tr.tri)),
        "s_points": len(sk.s_nodes),
        "c_points": len(sk.c_points),
        "rungs": {str(k): v for k, v in sorted(_count(sk.rung_reason.values()).items())},
    }
    if domain.name:
        mesh.attributes[NAME] = domain.name
    return Decomposition(domain, tr.samples, tr, sk, g, mesh, surface, t)


def _count(values) -> dict:
    out: dict = {}
    for v in values:
        out[v] = out.get(v, 0) + 1
    return out


def _check(mesh: QuadMesh, domain: Domain) -> None:
    chi = domain.euler()
    if mesh.euler() != chi:
        raise DecompositionError(f"the coarse mesh has Euler characteristic {mesh.euler()}, the domain {chi}")
    nb = len(boundary_loops(mesh))
    if nb != domain.n_boundaries():
        raise DecompositionError(f"the coarse mesh has {nb} boundary loops, the domain {domain.n_boundaries()}")
    bad = [f for f in mesh.faces() if mesh.face_kind(f) == "other"]
    if bad:
        raise DecompositionError(f"faces {bad[:5]} are neither quads nor pseudo-quads")
    if index_sum(mesh) != chi:
        raise DecompositionError("the index sum differs from the Euler characteristic")
    for f in mesh.faces():
        pts = np.array([mesh.vertex[v]["xyz"][:2] for v in mesh.face[f]])
        x, y = pts[:, 0], pts[:, 1]
        area = 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
        if area <= 0:
            mesh.attributes.setdefault(INVERTED_FACES, []).append(f)
