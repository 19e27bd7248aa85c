"""Areas of polygon faces and their vertices, for any face layout.

The area of a face is the norm of its *vector area* (half the sum of its fan's cross products;
for a quad ``(v2 - v0) x (v3 - v1) / 2``), exact for planar polygons. (The fabrication metrics
count a non-planar quad as a two-triangle panel instead: `topofind.metrics.panel_areas`.)

Examples
--------
>>> import numpy as np
>>> V = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0], [3, 0, 0]], float)
>>> face_areas(V, [[0, 1, 2, 3], [1, 4, 2]]).tolist()
[2.0, 0.5]
>>> vertex_areas(V, [[0, 1, 2, 3], [1, 4, 2]]).round(4).tolist()
[0.5, 0.6667, 0.6667, 0.5, 0.1667]
"""

from __future__ import annotations

import numpy as np

from .faces import group_faces

__all__ = ["vector_areas", "face_areas", "vertex_areas"]


def _blocks(faces):
    """``(face index, (g, s) vertex block)`` per face size; a `PolyMesh` is read as it stands."""
    if hasattr(faces, "size_groups"):  # a PolyMesh: padded faces, sizes known
        return faces.n_faces, [(idx, faces.faces[idx, : int(faces.face_sizes[idx[0]])]) for idx in faces.size_groups()]
    fg = group_faces(faces)
    return fg.number_of_faces, [(index, f) for _, (index, f) in sorted(fg.groups.items())]


def vector_areas(vertices, faces) -> np.ndarray:
    """(m, 3) vector areas of the faces (a `PolyMesh`, or any layout `group_faces` takes)."""
    X = np.asarray(vertices, float)
    m, blocks = _blocks(faces)
    out = np.empty((m, 3))
    for idx, F in blocks:  # a handful of face sizes, not a loop over vertices
        P = X[F]
        if F.shape[1] == 4:
            out[idx] = 0.5 * np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])
        else:
            d = P[:, 1:] - P[:, :1]
            out[idx] = 0.5 * np.cross(d[:, :-1], d[:, 1:]).sum(axis=1)
    return out


def face_areas(vertices, faces) -> np.ndarray:
    """Face areas: the norm of each face's vector area (exact for planar polygons).

    Examples
    --------
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(2, 1)
    >>> face_areas(m.vertices, m).tolist()
    [0.5, 0.5]
    """
    return np.linalg.norm(vector_areas(vertices, faces), axis=1)


def vertex_areas(vertices, faces) -> np.ndarray:
    """Tributary area of each vertex: every face gives ``area / size`` to each of its corners.

    Examples
    --------
    >>> from topofind.polygons import PolyMesh
    >>> m = PolyMesh.grid(2, 2)
    >>> vertex_areas(m.vertices, m).reshape(3, 3).tolist()[1]
    [0.125, 0.25, 0.125]
    """
    A = face_areas(vertices, faces)
    if hasattr(faces, "incidence"):  # a PolyMesh
        return faces.incidence() @ (A / faces.face_sizes)
    fg = group_faces(faces)
    out = np.zeros(len(vertices))
    for n, (index, f) in sorted(fg.groups.items()):
        np.add.at(out, f.ravel(), np.repeat(A[index] / n, n))
    return out
