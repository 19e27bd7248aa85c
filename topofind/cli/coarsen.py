"""``topofind coarsen DENSE -o COARSE.json``: the coarse quad mesh of a dense quad mesh.

DENSE is a topofind dense mesh (``.json``, as `topofind densify` writes it) or any mesh file
(topofind or COMPAS JSON, OBJ) of quads and pseudo-quads (triangles at a pole). The coarse mesh
keeps the dense keys of its vertices and records each strip's density in
``attributes.strip_densities`` ({"u-v": n}); ``topofind densify COARSE --strip-density u-v=n ...``
gives back the same dense topology. Exit 0 on success, 2 on a dense mesh that cannot be coarsened.
"""

from __future__ import annotations

import json

from topofind.errors import InputError

from ._common import read_mesh, write_mesh


def register(sub) -> None:
    p = sub.add_parser("coarsen", help="recover the coarse quad mesh of a dense quad mesh (strip densities recorded)")
    p.add_argument("dense", metavar="DENSE", help="dense mesh: topofind dense JSON, topofind/COMPAS JSON or OBJ")
    p.add_argument("-o", "--output", required=True, metavar="COARSE", help="output coarse mesh (.json or .obj)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def _arrays(path):
    """(vertices, quads, triangles, triangle poles) of a dense mesh file."""
    import numpy as np

    from topofind.formats.readers import load_json

    if str(path).lower().endswith(".json"):
        data = load_json(path)
        if isinstance(data, dict) and data.get("format") == "topofind/dense-mesh":
            from topofind.formats.dense import dense_from_dict

            d = dense_from_dict(data, source=str(path))
            return d.vertices, d.quads, d.triangles, d.triangle_pole
    mesh = read_mesh(path, allow_polygons=True)
    keys = sorted(mesh.vertex)
    index = {k: i for i, k in enumerate(keys)}
    quads, tris, poles = [], [], []
    for f in sorted(mesh.face):
        cycle = [index[v] for v in mesh.face[f]]
        if len(cycle) == 4 and f not in mesh.face_pole:
            quads.append(cycle)
        elif len(cycle) == 3 and f in mesh.face_pole:
            tris.append(cycle)
            poles.append(index[mesh.face_pole[f]])
        else:
            raise InputError(
                f"{path}: face {f} has {len(cycle)} vertices{' and no pole' if len(cycle) == 3 else ''}: "
                f"a dense mesh to coarsen has quads and pseudo-quads (triangles at a pole) only"
            )
    verts = np.array([mesh.xyz(k) for k in keys], float)
    return verts, np.array(quads, int).reshape(-1, 4), np.array(tris, int).reshape(-1, 3), np.array(poles, int)


def run(args) -> int:
    from topofind.engine.coarsening import CoarseningError, coarsen_faces

    vertices, quads, triangles, poles = _arrays(args.dense)
    try:
        coarse = coarsen_faces(vertices, quads, triangles, poles)
    except CoarseningError as exc:
        raise InputError(f"{args.dense}: {exc}") from None
    write_mesh(coarse, args.output)
    summary = {
        "vertices": coarse.number_of_vertices(),
        "edges": coarse.number_of_edges(),
        "faces": coarse.number_of_faces(),
        "poles": len(coarse.poles()),
        "strip_densities": coarse.attributes["strip_densities"],
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"coarsened {len(quads) + len(triangles)} dense faces to V/E/F {summary['vertices']}/{summary['edges']}/"
            f"{summary['faces']} ({summary['poles']} poles); wrote {args.output}"
        )
    return 0
