"""Faces of polygon meshes as arrays: compressed (`FaceList`), padded (`pad_faces`) and grouped by
degree (`group_faces`).

Every array mesh of topofind stores its faces in one of these three layouts:

* `FaceList`: the faces one after the other in ``indices``; face i is
  ``indices[offsets[i]:offsets[i + 1]]`` (patterns; dense meshes through `FaceList.from_blocks`);
* `pad_faces`: an (m, k) int array, -1 in the unused slots (`topofind.polygons.PolyMesh`: the
  relaxation and form finding);
* `group_faces`: one (g, n) block per vertex count n (the per-face geometry of the metrics).

Examples
--------
>>> faces = FaceList.from_lists([[0, 1, 4, 3], [1, 2, 5, 4]])
>>> len(faces), faces[1].tolist(), faces.degrees().tolist()
(2, [1, 2, 5, 4], [4, 4])
>>> pad_faces([[0, 1, 2, 3], [3, 3, 2, 4]]).tolist()
[[0, 1, 2, 3], [3, 2, 4, -1]]
>>> sorted(group_faces([[0, 1, 2, 3], [1, 4, 2]]).groups)
[3, 4]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterator, Sequence

import numpy as np

from topofind.errors import InputError

__all__ = ["FaceList", "centroids", "pad_faces", "FaceGroups", "group_faces"]


class FaceList:
    """Faces of any degree in compressed form; ``faces[i]`` is an int array.

    Parameters
    ----------
    indices : (H,) int array
        The vertex indices of all faces, one face after the other.
    offsets : (F + 1,) int array
        Face i is ``indices[offsets[i]:offsets[i + 1]]``; ``offsets[0] == 0``.
    """

    __slots__ = ("indices", "offsets")

    def __init__(self, indices, offsets) -> None:
        self.indices = np.ascontiguousarray(indices, dtype=np.int64).reshape(-1)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.int64).reshape(-1)
        if len(self.offsets) == 0 or self.offsets[0] != 0 or self.offsets[-1] != len(self.indices):
            raise ValueError("offsets must start at 0 and end at len(indices)")
        if (np.diff(self.offsets) < 0).any():
            raise ValueError("offsets must not decrease")

    @classmethod
    def from_lists(cls, faces: Sequence[Sequence[int]]) -> "FaceList":
        """From a list of vertex lists (or a 2-D array of equal-degree faces)."""
        if isinstance(faces, FaceList):
            return faces
        if hasattr(faces, "indices") and hasattr(faces, "offsets"):
            return cls(faces.indices, faces.offsets)
        if isinstance(faces, np.ndarray) and faces.ndim == 2:
            f = faces.astype(np.int64)
            return cls(f.ravel(), np.arange(len(f) + 1) * f.shape[1])
        sizes = np.fromiter((len(f) for f in faces), np.int64, count=len(faces))
        flat = np.fromiter((int(v) for f in faces for v in f), np.int64, count=int(sizes.sum()))
        return cls(flat, np.concatenate([[0], np.cumsum(sizes)]))

    @classmethod
    def from_blocks(cls, *blocks: np.ndarray) -> "FaceList":
        """Concatenate 2-D arrays of faces (one degree per block), in order."""
        blocks = [np.asarray(b, np.int64) for b in blocks if len(b)]
        if not blocks:
            return cls(np.zeros(0, np.int64), np.zeros(1, np.int64))
        sizes = np.concatenate([np.full(len(b), b.shape[1], np.int64) for b in blocks])
        return cls(np.concatenate([b.ravel() for b in blocks]), np.concatenate([[0], np.cumsum(sizes)]))

    @classmethod
    def from_items(cls, owner: np.ndarray, position: np.ndarray, value: np.ndarray, n_owners: int, min_degree: int = 3):
        """Faces assembled from scattered items: face ``o`` lists the values of the items with
        ``owner == o``, sorted by ``position``. Owners with fewer than ``min_degree`` items are
        dropped. Returns ``(faces, owners kept)``."""
        order = np.lexsort((position, owner))
        owner, value = owner[order], value[order]
        count = np.bincount(owner, minlength=n_owners)
        keep = count >= min_degree
        mask = keep[owner]
        kept = np.flatnonzero(keep)
        return cls(value[mask], np.concatenate([[0], np.cumsum(count[kept])])), kept

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, i: int) -> np.ndarray:
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(i)
        return self.indices[self.offsets[i] : self.offsets[i + 1]]

    def __iter__(self) -> Iterator[np.ndarray]:
        for i in range(len(self)):
            yield self.indices[self.offsets[i] : self.offsets[i + 1]]

    def __eq__(self, other) -> bool:
        if not (hasattr(other, "indices") and hasattr(other, "offsets")):
            return NotImplemented
        return np.array_equal(self.indices, other.indices) and np.array_equal(self.offsets, other.offsets)

    def degrees(self) -> np.ndarray:
        return np.diff(self.offsets)

    def face_of_corner(self) -> np.ndarray:
        """The face of every entry of ``indices``."""
        return np.repeat(np.arange(len(self)), self.degrees())

    def tolist(self) -> list[list[int]]:
        flat = self.indices.tolist()
        o = self.offsets.tolist()
        return [flat[o[i] : o[i + 1]] for i in range(len(o) - 1)]

    def __repr__(self) -> str:
        return f"<FaceList {len(self)} faces, degrees {sorted(set(self.degrees().tolist()))}>"


def centroids(vertices: np.ndarray, faces: FaceList) -> np.ndarray:
    """The mean of every face's vertices, (F, 3)."""
    if len(faces) == 0:
        return np.zeros((0, vertices.shape[1]))
    sums = np.add.reduceat(vertices[faces.indices], faces.offsets[:-1], axis=0)
    return sums / faces.degrees()[:, None]



def pad_faces(faces, n_vertices: int | None = None) -> np.ndarray:
    """Faces as a padded (m, k) int array (-1 fills), valid indices first in every row.

    Consecutive repeated vertices (a 2018-style pseudo-quad ``[p, p, a, b]``) and a last vertex
    equal to the first are removed, so a collapsed face becomes the polygon it really is.

    Parameters
    ----------
    faces : sequence of int sequences, or (m, k) int array with -1 padding
    n_vertices : int, optional
        When given, indices must lie in ``[0, n_vertices)``.

    Returns
    -------
    (m, k) int64 array

    Raises
    ------
    InputError
        A face with fewer than 3 distinct vertices, or an index out of range.

    Examples
    --------
    >>> pad_faces([[0, 1, 2, 3], [3, 3, 2, 4]]).tolist()
    [[0, 1, 2, 3], [3, 2, 4, -1]]
    """
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        F = np.asarray(faces, dtype=np.int64)
    else:
        rows = [np.asarray(f, dtype=np.int64).reshape(-1) for f in faces]
        k = max((len(r) for r in rows), default=3)
        F = np.full((len(rows), k), -1, dtype=np.int64)
        for i, r in enumerate(rows):  # once, at construction
            F[i, : len(r)] = r
    if F.size == 0:
        return F.reshape(0, max(F.shape[1] if F.ndim == 2 else 3, 3))
    valid = F >= 0
    # compact valid entries to the front (stable), then drop consecutive duplicates
    order = np.argsort(~valid, axis=1, kind="stable")
    F = np.take_along_axis(F, order, axis=1)
    valid = F >= 0
    size = valid.sum(axis=1)
    prev = np.roll(F, 1, axis=1)
    # previous of column 0 is the last valid entry of the row
    prev[:, 0] = F[np.arange(len(F)), np.maximum(size - 1, 0)]
    dup = valid & (F == prev)
    dup[size <= 1, :] = False
    if dup.any():
        F = np.where(dup, -1, F)
        order = np.argsort(F < 0, axis=1, kind="stable")
        F = np.take_along_axis(F, order, axis=1)
        valid = F >= 0
        size = valid.sum(axis=1)
    k = int(size.max()) if len(size) else 3
    F = F[:, : max(k, 3)]
    if (size < 3).any():
        i = int(np.flatnonzero(size < 3)[0])
        raise InputError(f"face {i} has fewer than 3 distinct vertices")
    if n_vertices is not None and len(F):
        bad = (F >= n_vertices) | (F < -1)
        if bad.any():
            i = int(np.flatnonzero(bad.any(axis=1))[0])
            raise InputError(f"face {i} names a vertex outside 0..{n_vertices - 1}")
    return F


@dataclass(frozen=True)
class FaceGroups:
    """Faces grouped by vertex count.

    Attributes
    ----------
    number_of_faces : int
        Total number of faces ``m``.
    sizes : ndarray, shape (m,), int
        Vertex count of each face, in input order.
    groups : dict[int, tuple[ndarray, ndarray]]
        ``n -> (index, faces)``: the input positions ``(g,)`` of the ``n``-gons and their vertex
        indices ``(g, n)``.
    """

    number_of_faces: int
    sizes: np.ndarray
    groups: dict = field(default_factory=dict)


def group_faces(faces: Any, triangles: Any = None, number_of_vertices: int | None = None) -> FaceGroups:
    """Group the faces by vertex count.

    Parameters
    ----------
    faces : (m, k) int array, or sequence of int sequences
        The faces. A 2-D array is one group of ``k``-gons, or, if it holds negative entries, faces
        padded with -1 after their vertices (the layout of `pad_faces`); a
        list may mix sizes. Consecutive repeated vertices (a 2018-style pseudo-quad
        ``[p, p, a, b]``, or a closing repeat of the first vertex) are dropped, so such a face
        counts as the polygon it really is.
    triangles : (t, 3) int array, optional
        Extra triangles, numbered after ``faces`` (the layout of
        `topofind.dense.DenseMesh`: quads first, then the pole triangles).
    number_of_vertices : int, optional
        If given, every index is checked to lie in ``[0, number_of_vertices)``.

    Returns
    -------
    FaceGroups

    Examples
    --------
    >>> g = group_faces([[0, 1, 2, 3], [1, 4, 2], [2, 4, 5, 6, 7]])
    >>> g.sizes.tolist(), sorted(g.groups)
    ([4, 3, 5], [3, 4, 5])
    >>> g.groups[4][0].tolist(), g.groups[4][1].tolist()
    ([0], [[0, 1, 2, 3]])
    >>> group_faces(np.arange(8).reshape(2, 4), np.zeros((1, 3), int) + [8, 9, 10]).sizes.tolist()
    [4, 4, 3]
    >>> group_faces(np.array([[0, 1, 2, 3], [3, 2, 4, -1]])).sizes.tolist()
    [4, 3]
    >>> group_faces([[5, 5, 6, 7]]).groups[3][1].tolist()
    [[5, 6, 7]]
    """
    parts: list[tuple[np.ndarray, np.ndarray]] = []  # (flat vertex indices, sizes)
    for block in (faces, triangles):
        if block is None:
            continue
        if isinstance(block, np.ndarray) and block.dtype != object:
            arr = np.asarray(block, dtype=np.int64)
            if arr.size == 0:
                continue
            if arr.ndim != 2:
                raise ValueError(f"a face array must be 2-D (m, k), not of shape {arr.shape}")
            if arr.min() < 0:  # -1 padded
                valid = arr >= 0
                if np.any(valid[:, 1:] & ~valid[:, :-1]):
                    raise ValueError("a padded face array must hold its vertices first, then -1")
                parts.append((arr[valid], valid.sum(axis=1)))
            else:
                parts.append((arr.ravel(), np.full(arr.shape[0], arr.shape[1], np.int64)))
        else:
            block = list(block)
            if not block:
                continue
            sizes = np.fromiter(map(len, block), np.int64, len(block))
            flat = np.concatenate([np.asarray(f, np.int64).ravel() for f in block])
            parts.append((flat, sizes))
    if not parts:
        return FaceGroups(0, np.zeros(0, np.int64), {})
    flat = np.concatenate([p[0] for p in parts])
    sizes = np.concatenate([p[1] for p in parts])
    if sizes.min() < 1:
        raise ValueError("every face needs at least 3 vertices")
    # drop consecutive (cyclic) repeats: pseudo-quads [p, p, a, b] become triangles
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    face = np.repeat(np.arange(sizes.size), sizes)
    at = np.arange(flat.size)
    prev = np.where(at == offsets[face], offsets[face] + sizes[face] - 1, at - 1)
    keep = flat != flat[prev]
    if not keep.all():
        flat, sizes = flat[keep], np.bincount(face[keep], minlength=sizes.size)
    if sizes.min() < 3:
        raise ValueError("every face needs at least 3 vertices")
    if number_of_vertices is not None and flat.size and (flat.min() < 0 or flat.max() >= number_of_vertices):
        raise ValueError(f"face vertex indices must lie in [0, {number_of_vertices})")
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    groups = {}
    for n in np.flatnonzero(np.bincount(sizes)).tolist():
        index = np.flatnonzero(sizes == n)
        groups[n] = (index, flat[offsets[index, None] + np.arange(n)])
    return FaceGroups(int(sizes.size), sizes, groups)
