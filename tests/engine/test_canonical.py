"""Certificates against the networkx oracle (WL hash + VF2), and symmetry classes of sites."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topofind.engine import apply_rule
from topofind.engine.canonical import BACKENDS, canonical_form, certificate
from topofind.engine.examples import annulus, grid, topology_0
from topofind.engine.isomorphism import canonical_hash, is_isomorphic
from topofind.engine.library import builtin_library
from topofind.engine.mesh import QuadMesh
from topofind.engine.symmetry import acts_on_strip, site_classes, site_orbits
from topofind.errors import RuleRefused

from strategies import edited_meshes
from support import relabelled

LIBRARY = builtin_library()
EDIT = {k: LIBRARY[k] for k in ("A", "G", "K", "J", "Gd", "E")}


def oracle(a: QuadMesh, b: QuadMesh) -> bool:
    return canonical_hash(a) == canonical_hash(b) and is_isomorphic(a, b)


@pytest.mark.parametrize("backend", BACKENDS)
@settings(max_examples=60)
@given(mesh=edited_meshes(EDIT, max_steps=4), seed=st.integers(0, 10**6), reflect=st.booleans())
def test_relabelled_and_reflected_meshes_share_the_certificate(backend, mesh, seed, reflect):
    other = relabelled(mesh, seed, reflect)
    assert oracle(mesh, other)
    assert certificate(mesh, backend) == certificate(other, backend)


@settings(max_examples=60)
@given(a=edited_meshes(EDIT, max_steps=3), b=edited_meshes(EDIT, max_steps=3))
def test_certificates_are_equal_exactly_when_the_oracle_says_isomorphic(a, b):
    for backend in BACKENDS:
        assert (certificate(a, backend) == certificate(b, backend)) == oracle(a, b)


def neighbours_sharing_invariants():
    """Pairs of one-step edits of topology 0 and grids with equal V/E/F and census (hard cases)."""
    from topofind.engine.enumeration import invariants

    pairs = []
    for base in (topology_0(), grid(3, 3), annulus(4, 2)):
        for name in ("G", "K", "A"):
            outs = []
            for m in LIBRARY[name].matches(base):
                c = base.copy()
                try:
                    apply_rule(c, LIBRARY[name], m.site)
                except RuleRefused:
                    continue
                outs.append(c)
            for i in range(len(outs)):
                for j in range(i + 1, len(outs)):
                    if invariants(outs[i]) == invariants(outs[j]):
                        pairs.append((outs[i], outs[j]))
    return pairs


def test_neighbours_with_equal_invariants_are_told_apart_as_the_oracle_does():
    pairs = neighbours_sharing_invariants()
    assert len(pairs) > 1000  # thousands of hard pairs, most of them isomorphic, some not
    rng = random.Random(0)
    sample = rng.sample(pairs, 1500)
    verdicts = [(certificate(a) == certificate(b), oracle(a, b)) for a, b in sample]
    assert all(c == o for c, o in verdicts)
    assert any(not o for _, o in verdicts) and any(o for _, o in verdicts)


def test_the_backends_agree_on_group_orders():
    for mesh in (topology_0(), grid(3, 3), grid(2, 5), annulus(6, 1)):
        orders = {canonical_form(mesh, backend=b).group_order for b in BACKENDS}
        assert len(orders) == 1
    assert canonical_form(grid(3, 3)).group_order == 8  # the square's dihedral group
    assert canonical_form(annulus(6, 1)).group_order == 24  # 12 rotations and reflections, and inside out


def test_generators_are_symmetries_with_their_orientation():
    for mesh in (topology_0(), grid(3, 3), annulus(5, 2)):
        for g in canonical_form(mesh).generators:
            assert g.preserving is not None
            faces = {frozenset(c) for c in mesh.face.values()}
            assert {frozenset(g.vertex[v] for v in c) for c in mesh.face.values()} == faces


@pytest.mark.parametrize("name", ["G", "K", "J", "A", "E"])
@pytest.mark.parametrize("mesh", [topology_0(), grid(3, 3), annulus(6, 1)], ids=["topology0", "grid3x3", "annulus6"])
def test_every_site_of_a_class_gives_the_same_topology(name, mesh):
    rule = LIBRARY[name]
    for orbit in site_orbits(mesh, rule):
        outcomes = set()
        for site in orbit:
            m = mesh.copy()
            try:
                apply_rule(m, rule, site)
                outcomes.add(certificate(m))
            except RuleRefused:
                outcomes.add("refused")
        assert len(outcomes) == 1, (name, orbit)


def test_site_classes_do_not_depend_on_the_keys():
    mesh = topology_0()
    other = relabelled(mesh, 7)
    for name in ("G", "J", "K"):
        rule = LIBRARY[name]
        a = [certificate(_applied(mesh, rule, s)) for s in site_classes(mesh, rule)]
        b = [certificate(_applied(other, rule, s)) for s in site_classes(other, rule)]
        assert a == b


def _applied(mesh, rule, site):
    m = mesh.copy()
    apply_rule(m, rule, site)
    return m


def test_strip_rules_are_recognised():
    assert acts_on_strip(LIBRARY["J"]) and acts_on_strip(LIBRARY["K"])
    assert not any(acts_on_strip(LIBRARY[n]) for n in ("A", "G", "Gd", "E", "K2"))
    assert len(site_classes(grid(3, 3), LIBRARY["K"])) == 2  # a middle strip, an outer strip


def test_a_reflection_symmetric_mesh_is_not_pruned_by_its_reflection():
    # after one G the mesh keeps only a mirror symmetry: every site is its own class
    m = _applied(topology_0(), LIBRARY["G"], (0, 1))
    form = canonical_form(m)
    assert form.group_order == 2 and not form.generators[0].preserving
    assert len(site_classes(m, LIBRARY["G"])) == len(list(LIBRARY["G"].matches(m)))


def test_keys_as_nodes_give_the_certificate_of_any_numbering():
    """A certificate numbers vertex nodes by key when the keys are 0..n-1 (enumeration's fast
    path), by position otherwise; both give the certificate of `canonical_form` with its group."""
    from topofind.engine.canonical import coloured_graph

    mesh = topology_0()
    apply_rule(mesh, LIBRARY["G"], (6, 7))
    assert mesh.next_vertex_key == mesh.number_of_vertices() and mesh.face_pole
    dense = coloured_graph(mesh, keys_as_nodes=True)
    assert dense.vertices == list(range(mesh.number_of_vertices()))
    assert len(dense.edges) == len(coloured_graph(mesh).edges)
    assert [(name, len(nodes)) for name, nodes in dense.classes] == [
        (name, len(nodes)) for name, nodes in coloured_graph(mesh).classes
    ]
    sparse = relabelled(mesh, 3)
    assert sparse.next_vertex_key > sparse.number_of_vertices()
    cert = certificate(mesh)
    assert cert == canonical_form(mesh).certificate == certificate(sparse) == canonical_form(sparse).certificate
    other = topology_0()
    apply_rule(other, LIBRARY["G"], (0, 1))  # another topology: another certificate, on the same path
    assert other.next_vertex_key == other.number_of_vertices()
    assert (certificate(other) == cert) == is_isomorphic(other, mesh)


@settings(max_examples=60)
@given(mesh=edited_meshes(EDIT, max_steps=4), seed=st.integers(0, 10**6))
def test_the_certificate_graph_gives_the_singularity_census(mesh, seed):
    """Enumeration takes a new result's census off the graph its certificate was computed on."""
    from topofind.engine.canonical import certificate_and_graph, coloured_graph
    from topofind.engine.topology import singularity_census

    for m in (mesh, relabelled(mesh, seed)):  # keys as nodes, and nodes by position
        cert, graph = certificate_and_graph(m, "nauty")
        assert cert == certificate(m, "nauty")
        assert graph.singularity_census() == singularity_census(m)
        assert coloured_graph(m).singularity_census() == singularity_census(m)


@settings(max_examples=80)
@given(mesh=edited_meshes(EDIT, max_steps=4))
def test_the_dense_graph_is_the_general_graph_renumbered(mesh):
    """Enumeration's graph builder (`_dense_graph`, vertex keys 0..n-1) against the general one:
    the same colour classes, the same edges once faces and markers are matched, the same
    certificate."""
    from topofind.engine.canonical import _digest, _nauty, coloured_graph

    if mesh.next_vertex_key != mesh.number_of_vertices():
        mesh = relabelled(mesh, 0)
        mesh = QuadMesh.from_vertices_and_faces(  # keys 0..n-1 again
            dict(enumerate(mesh.xyz(v) for v in sorted(mesh.vertex))),
            {f: [sorted(mesh.vertex).index(v) for v in c] for f, c in mesh.face.items()},
            poles={f: sorted(mesh.vertex).index(p) for f, p in mesh.face_pole.items()})
    dense, general = coloured_graph(mesh, keys_as_nodes=True), coloured_graph(mesh)
    assert dense.vertices == list(range(mesh.number_of_vertices())) == sorted(general.vertices)

    def vertex_classes(graph):  # vertex nodes named by their keys
        return [(k, sorted(graph.vertices[x] for x in c)) for k, c in graph.classes if k[0] == "v"]

    assert vertex_classes(dense) == vertex_classes(general)
    assert [(k, len(c)) for k, c in dense.classes] == [(k, len(c)) for k, c in general.classes]

    def named(graph):  # a vertex node -> its key, a face node -> its face, a marker -> its face too
        nv, nf = len(graph.vertices), len(graph.faces)
        markers = {}
        for j, f in enumerate(graph.faces):
            for x in graph.adjacency[nv + j]:
                if x >= nv + nf:
                    markers[x] = f
        name = {nv + j: ("f", f) for j, f in enumerate(graph.faces)} | {x: ("m", f) for x, f in markers.items()}
        label = lambda x: ("v", graph.vertices[x]) if x < nv else name[x]  # noqa: E731
        return {frozenset((label(a), label(b))) for a, b in graph.edges}
    assert named(dense) == named(general)
    assert _digest("nauty", dense, _nauty(dense, False)[0]) == _digest("nauty", general, _nauty(general, False)[0])
