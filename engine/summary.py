"""A mesh's summary as reported by ``topofind info`` (the ``--json`` form is a contract).

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> s = summarize(topology_0())
>>> s["vertices"], s["edges"], s["faces"], s["euler"], s["boundaries"], s["strips"]
(20, 32, 12, 0, 2, 9)
>>> s["singularities"]
{'interior': {'5': 4}, 'boundary': {'2': 4}}
"""

from __future__ import annotations

from .mesh import MeshError, QuadMesh
from .strips import collect_strips
from .topology import boundary_loops, singularity_census
from .validity import problems

__all__ = ["summarize", "format_summary"]


def summarize(mesh: QuadMesh) -> dict:
    """V, E, F, chi, boundaries, faces by kind, poles, strips, singularity census, problems."""
    kinds = [mesh.face_kind(f) for f in mesh.face]
    try:
        strips = collect_strips(mesh)
        n_strips = len(strips)
        strip_lengths = sorted(len(s) for s in strips)
        closed = sum(1 for s in strips if s.closed)
    except MeshError:
        n_strips, strip_lengths, closed = None, [], None
    census = singularity_census(mesh)
    found = problems(mesh)
    return {
        "vertices": mesh.number_of_vertices(),
        "edges": mesh.number_of_edges(),
        "faces": mesh.number_of_faces(),
        "euler": mesh.euler(),
        "boundaries": len(boundary_loops(mesh)),
        "quads": kinds.count("quad"),
        "pseudo_quads": kinds.count("pseudo_quad"),
        "other_faces": kinds.count("other"),
        "poles": len(mesh.poles()),
        "strips": n_strips,
        "strip_lengths": strip_lengths,
        "closed_strips": closed,
        "singularities": {w: {str(k): c for k, c in census[w].items()} for w in ("interior", "boundary")},
        "valid": not found,
        "problems": [p.message for p in found],
    }


def _census_text(counts: dict) -> str:
    return ", ".join(f"{c} x {k}-valent" for k, c in counts.items()) or "none"


def format_summary(s: dict, name: str = "") -> str:
    """The human-readable form of `summarize`'s result."""
    lines = [
        f"{name}" if name else "mesh",
        f"  V / E / F        {s['vertices']} / {s['edges']} / {s['faces']}",
        f"  Euler            {s['euler']}",
        f"  boundaries       {s['boundaries']}",
        f"  faces            {s['quads']} quads, {s['pseudo_quads']} pseudo-quads, {s['other_faces']} other",
        f"  poles            {s['poles']}",
        f"  strips           {s['strips'] if s['strips'] is not None else 'n/a (not a quad mesh)'}"
        + (f" (lengths {s['strip_lengths']}, {s['closed_strips']} closed)" if s["strips"] else ""),
        f"  singular inside  {_census_text(s['singularities']['interior'])}",
        f"  singular border  {_census_text(s['singularities']['boundary'])}",
        f"  valid            {'yes' if s['valid'] else 'no'}",
    ]
    lines += [f"    - {p}" for p in s["problems"]]
    return "\n".join(lines)
