"""The singularity census counts what `singularities` lists, on edited meshes with poles and holes."""

from __future__ import annotations

from collections import Counter

from hypothesis import given, settings

from topofind.engine.library import builtin_library
from topofind.engine.topology import singularities, singularity_census

from strategies import edited_meshes

LIBRARY = builtin_library()
EDIT = {k: LIBRARY[k] for k in ("A", "G", "K", "J", "Gd", "E", "D")}


@settings(max_examples=40)
@given(mesh=edited_meshes(EDIT, max_steps=4))
def test_the_census_counts_the_listed_singularities(mesh):
    counts = {"interior": Counter(), "boundary": Counter()}
    for where, valence in singularities(mesh).values():
        counts[where][valence] += 1
    assert singularity_census(mesh) == {w: dict(sorted(c.items())) for w, c in counts.items()}
