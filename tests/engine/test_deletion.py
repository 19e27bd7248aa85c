"""Strip deletion keeping the boundaries (engine/deletion.py, rule Jb). Expected counts: the
authors' compas_singular delete_strips(preserve_boundaries=True) runs on topology 0, as recorded
in strip-grammar.md §3 (copied from that record)."""

import pytest

from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.runner import Runner
from topofind.engine.validity import problems


def census(mesh):
    inner = {}
    for v in mesh.vertex:
        if not mesh.is_boundary_vertex(v):
            inner[mesh.valence(v)] = inner.get(mesh.valence(v), 0) + 1
    return inner, None

LIB = builtin_library()


def test_two_opposite_radials_keep_the_hole():
    m = topology_0()
    plain = Runner(LIB).run(topology_0(), "J@(14,6)-J@(13,5)")
    assert plain.stop_reason == "refused" and "pinch" in plain.message  # plain J keeps refusing
    report = Runner(LIB).run(m, "Jb@(14,6)-Jb@(13,5)")
    assert report.stop_reason == "completed"
    assert (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()) == (20, 32, 12)
    assert census(m)[0] == {4: 2, 6: 2}
    assert problems(m, euler=0, boundaries=2) == []


def test_ring_deletion_is_plain():
    m = topology_0()
    assert Runner(LIB).run(m, "Jb@(14,11)").stop_reason == "completed"
    assert (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()) == (16, 24, 8)


def test_a_whole_boundary_cannot_be_kept_and_nothing_changes():
    m = grid(1, 1)
    before = m.state()
    report = Runner(LIB).run(m, "Jb@(0,1)")
    assert report.stop_reason == "refused"
    assert m.state() == before


@pytest.mark.parametrize("site", [(0, 1), (1, 6), (5, 6), (6, 11)])
def test_jb_on_grids_is_valid_or_refused(site):
    m = grid(4, 1) if site[1] < 10 else grid(4, 2)
    before = m.state()
    report = Runner(LIB).run(m, f"Jb@{site}".replace(" ", ""))
    if report.stop_reason == "completed":
        assert problems(m, euler=1, boundaries=1) == []
    else:
        assert m.state() == before
