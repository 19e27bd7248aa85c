"""The coarse quad mesh: construction, keys, journal, queries, strips, validity, isomorphism."""

import pytest

from topofind.engine import (
    MeshError,
    QuadMesh,
    TopologySet,
    boundary_loops,
    canonical_hash,
    collect_strips,
    index_sum,
    is_isomorphic,
    polyedge,
    problems,
    singularity_census,
    strip_of_edge,
)
from topofind.engine.examples import annulus, grid, topology_0


def square():
    return QuadMesh.from_vertices_and_faces({0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1)}, [[0, 1, 2, 3]])


class TestConstruction:
    def test_single_quad_counts(self):
        m = square()
        assert (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces(), m.euler()) == (4, 4, 1, 1)

    def test_topology_0_matches_the_paper(self):
        m = topology_0()
        assert (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces()) == (20, 32, 12)
        assert m.euler() == 0 and len(boundary_loops(m)) == 2
        assert singularity_census(m) == {"interior": {5: 4}, "boundary": {2: 4}}
        assert sorted(v for v in m.vertex if m.is_corner(v)) == [0, 3, 16, 19]

    def test_non_manifold_edge_is_refused(self):
        m = square()
        with pytest.raises(MeshError, match="two faces on the same side"):
            m.add_face([0, 1, 2, 3])

    @pytest.mark.parametrize("cycle", [[0, 1, 1, 2], [0, 1], [0, 1, 9, 2]])
    def test_bad_faces_are_refused(self, cycle):
        with pytest.raises(MeshError):
            QuadMesh.from_vertices_and_faces({0: (0, 0), 1: (1, 0), 2: (1, 1)}, [cycle])

    def test_pole_must_be_in_its_face(self):
        with pytest.raises(MeshError, match="pole 5"):
            QuadMesh.from_vertices_and_faces({0: (0, 0), 1: (1, 0), 2: (1, 1)}, {0: [0, 1, 2]}, poles={0: 5})

    def test_new_keys_are_larger_than_any_used(self):
        m = QuadMesh.from_vertices_and_faces({7: (0, 0), 3: (1, 0), 5: (1, 1), 1: (0, 1)}, {9: [7, 3, 5, 1]})
        assert m.add_vertex((2, 2)) == 8
        m.delete_face(9)
        assert m.add_face([7, 3, 5, 1]) == 10


class TestJournal:
    def test_failed_transaction_restores_everything(self):
        m = topology_0()
        before = m.state()
        with pytest.raises(RuntimeError):
            with m.transaction():
                m.delete_face(0)
                x = m.add_vertex((5, 5))
                m.add_face([0, 1, x])
                m.insert_on_side(1, 1, 2, [m.add_vertex((5, 1))])
                m.set_position(3, (0, 0, 0))
                raise RuntimeError("boom")
        assert m.state() == before

    def test_nested_transaction_rolls_back_only_the_inner_part(self):
        m = square()
        with m.transaction():
            m.add_vertex((3, 3))
            snapshot = m.state()
            with pytest.raises(ValueError):
                with m.transaction():
                    m.add_vertex((4, 4))
                    raise ValueError
            assert m.state() == snapshot
        assert m.number_of_vertices() == 5


class TestStrips:
    def test_topology_0_has_nine_strips_of_the_expected_lengths(self):
        strips = collect_strips(topology_0())
        assert sorted(len(s) for s in strips) == [2, 2, 2, 2, 3, 3, 3, 3, 4]
        assert [s.closed for s in strips].count(True) == 1

    def test_strip_orientation_puts_each_face_on_the_left_of_its_rung(self):
        m = topology_0()
        s = strip_of_edge(m, 5, 8)  # the ring around the opening
        assert s.closed and len(s) == 4
        for rung, face in zip(s.rungs, s.faces):
            assert m.halfedge[rung[0]][rung[1]] == face

    def test_grid_strips(self):
        assert len(collect_strips(grid(4, 3))) == 7
        assert len(collect_strips(annulus(6, 2))) == 6 + 2

    def test_strip_ends_at_a_pole(self):
        # a pseudo-quad fan: two triangles with pole 0 and a quad
        m = QuadMesh.from_vertices_and_faces(
            {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1), 4: (2, 0), 5: (2, 1)},
            {0: [0, 1, 2], 1: [0, 2, 3], 2: [1, 4, 5, 2]}, poles={0: 0, 1: 0})
        s = strip_of_edge(m, 1, 2)
        assert s.ends == ("pole", "boundary") or s.ends == ("boundary", "pole")
        turning = strip_of_edge(m, 0, 1)
        assert set(turning.faces) == {0, 1} and turning.ends == ("boundary", "boundary")

    def test_polyedge_goes_straight_through_regular_vertices(self):
        m = grid(3, 3)
        assert polyedge(m, 4, 5) == [4, 5, 6, 7]
        assert polyedge(topology_0(), 8, 5) == [8, 5]  # 5 is singular


class TestValidity:
    def test_index_sum_equals_euler(self):
        for m in (topology_0(), grid(3, 2), annulus(5, 3)):
            assert index_sum(m) == m.euler()
            assert problems(m) == []

    def test_problems_lists_every_problem(self):
        m = topology_0()
        m.add_vertex((0, 0))
        m.delete_face(0)
        m.add_face([0, 1, 5])  # a triangle without a pole
        kinds = sorted(p.kind for p in problems(m))
        assert kinds == ["isolated_vertex", "not_quad"]

    def test_pinched_vertex_is_reported(self):
        # two quads sharing only vertex 2
        m = QuadMesh.from_vertices_and_faces(
            {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1), 4: (2, 1), 5: (2, 2), 6: (1, 2)},
            [[0, 1, 2, 3], [2, 4, 5, 6]])
        assert "non_manifold_vertex" in [p.kind for p in problems(m)]


class TestIsomorphism:
    def test_relabelled_and_mirrored_meshes_are_isomorphic(self):
        a = grid(2, 3)
        b = grid(3, 2)
        assert canonical_hash(a) == canonical_hash(b) and is_isomorphic(a, b)

    def test_different_topologies_differ(self):
        s = TopologySet()
        assert s.add(grid(2, 2)) and s.add(grid(1, 4)) and not s.add(grid(4, 1))
        assert len(s) == 2
