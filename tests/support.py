"""Helpers shared by tests of several folders (tests/ is on pytest's path)."""

import json
import random

import numpy as np

from topofind.engine.examples import grid
from topofind.engine.mesh import QuadMesh
from topofind.engine.topology import boundary_loops, index_sum
from topofind.exploration.study import load_study
from topofind.formats import write_mesh

SURFACE = {"type": "height-grid", "x": [-1.0, 13.0], "y": [-1.0, 9.0], "z": [[1.0, 1.5], [1.5, 2.0]]}


def write_study(folder, structure="", designs=None, densify="target_length = 2.0\nquick_target_length = 4.0",
                conditions='M1 = "boundary"\nM3 = "corners"'):
    write_mesh(grid(3, 2, size=4.0), folder / "start.json")
    (folder / "surface.json").write_text(json.dumps(SURFACE))
    designs = designs or [("plain", ""), ("pole", "G@(0,1)"), ("collapsed", "J@(0,1)")]
    text = [
        '[study]\nname = "small"\nstart = "start.json"\nsurface = "surface.json"\n',
        f"[densify]\n{densify}\n", "[relax]\niterations = 5\n",
        '[structure]\nthickness = 0.01\nD_max = 1.0\n' + structure + "\n",
        f"[structure.conditions]\n{conditions}\n",
    ]
    for name, seq in designs:
        text.append(f'[[design]]\nname = "{name}"\nsequence = "{seq}"\n')
    path = folder / "study.toml"
    path.write_text("\n".join(text))
    return load_study(path)


def assert_valid(mesh, domain):
    assert mesh.euler() == domain.euler()
    assert len(boundary_loops(mesh)) == domain.n_boundaries()
    assert index_sum(mesh) == mesh.euler()
    for f in mesh.faces():
        assert mesh.face_kind(f) in ("quad", "pseudo_quad"), (f, mesh.face[f])
    polys = mesh.attributes["edge_polylines"]
    assert len(polys) == mesh.number_of_edges()
    for u, v in mesh.edges():
        pl = np.asarray(polys[f"{u}-{v}"])
        assert np.allclose(pl[0], mesh.vertex[u]["xyz"][:2]) and np.allclose(pl[-1], mesh.vertex[v]["xyz"][:2])


def relabelled(mesh: QuadMesh, seed: int, reflect: bool = False) -> QuadMesh:
    """The same topology with shuffled vertex and face keys (and every face reversed if reflect)."""
    rng = random.Random(seed)
    vkeys = list(mesh.vertex)
    new = rng.sample(range(10 * len(vkeys) + 10), len(vkeys))
    vmap = dict(zip(vkeys, new))
    fkeys = list(mesh.face)
    fnew = rng.sample(range(10 * len(fkeys) + 10), len(fkeys))
    faces, poles = {}, {}
    for f, g in zip(fkeys, fnew):
        cycle = [vmap[v] for v in mesh.face[f]]
        faces[g] = cycle[::-1] if reflect else cycle
        if f in mesh.face_pole:
            poles[g] = vmap[mesh.face_pole[f]]
    xyz = {vmap[v]: mesh.xyz(v) for v in vkeys}
    return QuadMesh.from_vertices_and_faces(xyz, faces, poles=poles)
