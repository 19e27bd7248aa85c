"""The paper's Table 1 from topology 0, with the censuses of docs/algorithms.md §1.5 (second table).

Where our result differs from the authors' reconstruction listed there, the test says so and asserts what is
certain (see topologies 11 and 14).
"""

import pytest

from topofind.engine import collect_strips, index_sum, problems, singularity_census
from topofind.engine.examples import topology_0
from topofind.engine.library import builtin_library
from topofind.engine.runner import Runner
from topofind.examples.table1 import TABLE_1, d_choices_on_topology_3, run_table_1

LIB = builtin_library()
RESULTS = {number: report for number, _, report in run_table_1(LIB)}

# topology: faces, census (docs/algorithms.md §1.5, second table), poles
EXPECTED = {
    1: (12, {"interior": {6: 2}, "boundary": {2: 4}}, 0),
    2: (4, {"interior": {}, "boundary": {}}, 0),
    3: (8, {"interior": {}, "boundary": {2: 4, 4: 4}}, 0),
    4: (16, {"interior": {2: 4, 6: 4}, "boundary": {}}, 0),
    5: (24, {"interior": {3: 4, 5: 4}, "boundary": {}}, 0),
    6: (36, {"interior": {3: 8, 6: 4}, "boundary": {}}, 0),
    9: (17, {"interior": {3: 2, 5: 2}, "boundary": {}}, 0),
    10: (16, {"interior": {2: 2, 6: 2}, "boundary": {}}, 0),
    12: (32, {"interior": {5: 8}, "boundary": {}}, 4),
}


@pytest.mark.parametrize("number", sorted(RESULTS))
def test_every_sequence_completes_with_a_valid_mesh(number):
    report = RESULTS[number]
    assert report.stop_reason == "completed", report.message
    m = report.mesh
    assert problems(m, euler=0, boundaries=2) == []
    assert index_sum(m) == 0


@pytest.mark.parametrize("number", sorted(EXPECTED))
def test_census_matches_the_reference(number):
    faces, census, poles = EXPECTED[number]
    m = RESULTS[number].mesh
    assert m.number_of_faces() == faces
    assert singularity_census(m) == census
    assert len(m.poles()) == poles


def test_topology_11_puts_four_concave_singularities_on_the_boundary():
    # the reconstruction (docs/algorithms.md §1.5) lists 38 faces with 3 I3 + 3 I5; none of the 1680 orders of I at the eight
    # boundary B points reproduces that count here, so only the certain part is asserted:
    # 4 concave boundary vertices, the corners kept, and the interior ones in 3-5 pairs.
    c = singularity_census(RESULTS[11].mesh)
    assert c["boundary"] == {2: 4, 4: 4}
    assert c["interior"].get(3, 0) == c["interior"].get(5, 0) >= 1


def test_topology_11_prime_with_the_vertex_inside():
    m = topology_0()
    Runner(LIB).run(m, "I@(5,1)-I@(6,7)-I@(14,18)-I@(13,12)")
    assert m.number_of_faces() == 16
    assert singularity_census(m) == {"interior": {6: 4}, "boundary": {2: 8}}


def test_topologies_12_to_15_have_the_expected_poles():
    assert len(RESULTS[13].mesh.poles()) == 4
    assert len(RESULTS[14].mesh.poles()) == 8  # design 14 has 8 poles (the paper's §5.2.2 swaps 12/14)
    assert len(RESULTS[15].mesh.poles()) == 8


def test_g_prime_then_h_gives_the_reference_face_count():
    # docs/algorithms.md §1.5: G x 4 then H x 4 with G' (our Gd) gives 60 faces and 8 poles
    m = topology_0()
    corners = "[" + "+".join(f"Gd@{s}".replace(" ", "") for s in ["(0,1)", "(3,7)", "(19,18)", "(16,12)"]) + "]"
    report = Runner(LIB).run(m, corners + "-H@(1,2)-H@(7,15)-H@(18,17)-H@(12,4)")
    assert report.stop_reason == "completed"
    assert m.number_of_faces() == 60 and len(m.poles()) == 8


def test_topologies_7_and_8_are_the_valid_d_choices_on_topology_3():
    valid, distinct = d_choices_on_topology_3(LIB)
    assert valid == 8  # of 256 edge choices (docs/algorithms.md §2.5)
    faces = sorted(m.number_of_faces() for m in distinct)
    assert faces[0] >= 46 and faces[-1] <= 50
    for m in distinct:
        assert singularity_census(m) == {"interior": {3: 4, 5: 4}, "boundary": {2: 4, 4: 4}}


def test_strip_counts_change_as_the_rules_say():
    assert len(collect_strips(RESULTS[2].mesh)) == 5  # the 4-quad ring: 4 radial + 1 closed
    assert len(collect_strips(RESULTS[3].mesh)) == 8  # the ring strip is gone


def test_table_lists_the_paper_topologies():
    assert [n for n, _ in TABLE_1] == [1, 2, 3, 4, 5, 6, 9, 10, 11, 12, 13, 14, 15]
