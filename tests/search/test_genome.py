import random

from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.engine.examples import topology_0
from topofind.engine.isomorphism import is_isomorphic
from topofind.engine.library import builtin_library
from topofind.engine.mesh import QuadMesh
from topofind.engine.runner import Runner
from topofind.search.genome import OFF, SCOPES, decode, genome_of_sequence
from topofind.search.sites import candidate_sites

LIBRARY = builtin_library()
ALPHABET = ["A", "B", "D", "G", "H", "I", "J", "K"]


def relabelled(mesh, seed):
    """The same mesh with its vertex and face keys permuted (and new key counters)."""
    rng = random.Random(seed)
    vkeys = list(mesh.vertex)
    new = rng.sample(range(100, 100 + 3 * len(vkeys)), len(vkeys))
    vmap = dict(zip(vkeys, new))
    fkeys = list(mesh.face)
    fnew = rng.sample(range(50, 50 + 3 * len(fkeys)), len(fkeys))
    faces = {fn: [vmap[v] for v in mesh.face[f]] for f, fn in zip(fkeys, fnew)}
    poles = {fn: vmap[mesh.face_pole[f]] for f, fn in zip(fkeys, fnew) if f in mesh.face_pole}
    return QuadMesh.from_vertices_and_faces({vmap[v]: mesh.xyz(v) for v in vkeys}, faces, poles=poles)


genes = st.lists(st.tuples(st.sampled_from([OFF, *ALPHABET]), st.floats(0, 0.999), st.sampled_from(SCOPES)),
                 min_size=1, max_size=4)


@settings(max_examples=25, deadline=None)
@given(genes, st.integers(0, 1000))
def test_the_same_genome_on_a_relabelled_mesh_gives_an_isomorphic_design(genome, seed):
    start = topology_0()
    a = decode(start, genome, LIBRARY)
    b = decode(relabelled(start, seed), genome, LIBRARY)
    assert is_isomorphic(a.mesh, b.mesh)
    assert [s["status"] == "applied" for s in a.steps] == [s["status"] == "applied" for s in b.steps]
    assert a.certificate == b.certificate


@settings(max_examples=25, deadline=None)
@given(genes, st.integers(0, 4))
def test_decoding_on_from_a_prefix_s_decoding_gives_the_decoding_from_the_start(genome, k):
    start, k = topology_0(), min(k, len(genome))
    prefix = decode(start, genome[:k], LIBRARY)
    whole, resumed = decode(start, genome, LIBRARY), decode(start, genome, LIBRARY, prefix=prefix)
    assert (resumed.sequence, resumed.steps, resumed.certificate) == (whole.sequence, whole.steps, whole.certificate)
    assert decode(start, genome[:k], LIBRARY).certificate == prefix.certificate  # the prefix's mesh was copied


def test_decoding_is_deterministic_and_the_sequence_replays_the_design():
    start = topology_0()
    genome = [("G", 0.1, "orbit"), ("J", 0.7), (OFF, 0.2), ("K", 0.5, "orbit")]
    a, b = decode(start, genome, LIBRARY), decode(start, genome, LIBRARY)
    assert a.sequence == b.sequence and a.mesh.state() == b.mesh.state()
    replay = start.copy()
    assert Runner(LIBRARY).run(replay, a.sequence).stop_reason == "completed"
    assert replay.state() == a.mesh.state()  # the same keys: explore sees the same mesh


def test_a_step_that_is_refused_is_skipped_and_kept_in_the_record():
    start = topology_0()
    d = decode(start, [("PQS", 0.5), ("J", 0.0)], LIBRARY)  # PQS needs a pseudo-quad: there is none
    assert d.steps[0]["status"].startswith("skipped: rule PQS applies nowhere")
    assert d.steps[1]["status"] == "applied" and d.sequence.startswith("J@")


def test_sites_are_one_per_symmetry_class_in_a_key_free_order():
    start = topology_0()
    for name in ALPHABET:
        sites = candidate_sites(start, LIBRARY[name])
        assert len(set(sites)) == len(sites) <= len(list(LIBRARY[name].matches(start)))


def test_a_study_sequence_becomes_a_genome_that_decodes_to_it():
    start = topology_0()
    genome = genome_of_sequence(start, "J@(5,8)", LIBRARY, 3)
    assert genome is not None and len(genome) == 3 and genome[1][0] == OFF
    mesh = start.copy()
    Runner(LIBRARY).run(mesh, "J@(5,8)")
    assert is_isomorphic(decode(start, genome, LIBRARY).mesh, mesh)
    assert genome_of_sequence(start, "J@(5,8)-J@(0,1)", LIBRARY, 1) is None  # more steps than genes


def test_an_orbit_gene_applies_the_rule_at_the_four_symmetric_corners_as_table_1_does():
    start = topology_0()
    d = decode(start, [("G", 0.0, "orbit")], LIBRARY)
    assert d.sequence.startswith("[G@") and d.sequence.count("+") == 3
    table1 = start.copy()
    Runner(LIBRARY).run(table1, "[G@(0,1)+G@(3,7)+G@(19,18)+G@(16,12)]")
    assert is_isomorphic(d.mesh, table1)
    single = decode(start, [("G", 0.0, "site")], LIBRARY)
    assert single.sequence.count("@") == 1 and not is_isomorphic(single.mesh, table1)


def test_an_orbit_of_strips_is_collapsed_one_strip_after_the_other():
    d = decode(topology_0(), [("J", 0.0, "orbit")], LIBRARY)
    assert "[" not in d.sequence and d.sequence.count("J@") > 1
    replay = topology_0()
    assert Runner(LIBRARY).run(replay, d.sequence).stop_reason == "completed"
    assert replay.state() == d.mesh.state()


TABLE1 = {"2": "J@(0,4)-J@(14,15)-J@(12,16)-J@(12,13)", "12": "[G@(0,1)+G@(3,7)+G@(19,18)+G@(16,12)]",
          "14": "[G@(0,1)+G@(3,7)+G@(19,18)+G@(16,12)]-H@(1,2)-H@(7,15)-H@(18,17)-H@(12,4)"}


def test_table_1_designs_become_orbit_genes():
    start = topology_0()
    for name, sequence in TABLE1.items():
        genome = genome_of_sequence(start, sequence, LIBRARY, 3)
        assert genome is not None, name
        assert all(g[2] == "orbit" for g in genome if g[0] != OFF), name
        mesh = start.copy()
        Runner(LIBRARY).run(mesh, sequence)
        assert is_isomorphic(decode(start, genome, LIBRARY).mesh, mesh), name
    assert genome_of_sequence(start, "[G@(0,1)+G@(3,7)]", LIBRARY, 3) is None  # half an orbit: no gene


every_rule = st.lists(st.tuples(st.sampled_from([OFF, *sorted(LIBRARY)]), st.floats(0, 0.999), st.sampled_from(SCOPES)),
                      min_size=1, max_size=4)


@settings(max_examples=20, deadline=None)
@given(every_rule)
def test_a_decoded_sequence_replays_to_the_same_mesh_with_any_rule(genome):
    start = topology_0()
    d = decode(start, genome, LIBRARY)  # polyedge rules (S) write their polyedge as the site
    replay = start.copy()
    report = Runner(LIBRARY).run(replay, d.sequence) if d.sequence else None
    assert report is None or report.stop_reason == "completed", (d.sequence, report.message)
    assert replay.state() == d.mesh.state()


def test_an_orbit_of_crossing_strips_collapses_alike_on_relabelled_copies():
    # which key of a collapsed rung survives depends on the keys: the later strips of the orbit
    # must be found through the survivors, not through the keys they had
    start = topology_0()
    for u in (0.1, 0.5, 0.9):
        a = decode(start, [("J", u, "orbit")], LIBRARY)
        for seed in range(40):
            b = decode(relabelled(start, seed), [("J", u, "orbit")], LIBRARY)
            assert b.sequence.count("J@") == a.sequence.count("J@") and is_isomorphic(a.mesh, b.mesh), (u, seed)


LIZARDS = ["L[ata]", "L[atpta]", "L[atttta]"]
lizard_genes = st.lists(st.tuples(st.sampled_from([OFF, "G", "J", *LIZARDS]), st.floats(0, 0.999), st.sampled_from(SCOPES)),
                        min_size=1, max_size=3)


@settings(max_examples=20, deadline=None)
@given(lizard_genes, st.integers(0, 1000))
def test_a_lizard_gene_on_a_relabelled_mesh_gives_an_isomorphic_design(genome, seed):
    start = topology_0()
    a = decode(start, genome, LIBRARY)
    b = decode(relabelled(start, seed), genome, LIBRARY)
    assert [s["status"] == "applied" for s in a.steps] == [s["status"] == "applied" for s in b.steps]
    assert a.certificate == b.certificate


def test_a_lizard_gene_adds_a_strip_and_its_sequence_replays():
    start = topology_0()
    d = decode(start, [("L[atttta]", 0.0, "orbit"), ("L[atttta]", 0.9, "site")], LIBRARY)
    assert [s["status"] for s in d.steps] == ["applied", "applied"]
    assert d.steps[0]["applied"].count("L[atttta]@") == 4  # a ring round each of the four symmetric faces
    assert d.mesh.number_of_faces() > start.number_of_faces()
    replay = start.copy()
    assert Runner(LIBRARY).run(replay, d.sequence).stop_reason == "completed"
    assert replay.state() == d.mesh.state()


def test_a_lizard_walk_that_is_refused_is_skipped():
    start = topology_0()
    d = decode(start, [("L[aptta]", 0.99, "orbit")], LIBRARY)  # ends inside the mesh: refused
    assert d.steps[0]["status"].startswith("skipped: lizard string 'aptta'")
    assert d.sequence == "" and d.mesh.state() == start.state()


def test_a_sequence_with_a_lizard_step_has_a_genome():
    start = topology_0()
    sequence = "J@(5,8)-L[atttta]@(0,1)"
    genome = genome_of_sequence(start, sequence, LIBRARY, 3)
    assert genome is not None and genome[1][0] == "L[atttta]"
    target = start.copy()
    Runner(LIBRARY).run(target, sequence)
    assert is_isomorphic(decode(start, genome, LIBRARY).mesh, target)
    assert genome_of_sequence(start, "L[ata]@(1,5)", LIBRARY, 3) is None  # the walk is refused there
