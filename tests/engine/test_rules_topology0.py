"""Every rule of the library on topology 0 and on small inline meshes (docs/algorithms.md §1.5).

Vertex keys follow the built-in topology 0: corners 0, 3, 16, 19; 5-valent vertices 5, 6, 13, 14;
opening 8, 9, 11, 10; vertex 1 is the bottom-side point grafted to 5, and 0-4 a boundary edge.
"""

import pytest

from topofind.engine import apply_batch, apply_rule, collect_strips, index_sum, problems, singularity_census
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.errors import RuleRefused

LIB = builtin_library()


def census(m):
    return singularity_census(m)


def summary(m):
    return (m.number_of_vertices(), m.number_of_edges(), m.number_of_faces())


# rule, site, V/E/F, census after, poles, strips  (docs/algorithms.md §1.5, first table)
EXPECTED = [
    ("A", (0, 1), (21, 34, 13), {"interior": {2: 1, 5: 3, 6: 1}, "boundary": {2: 3}}, 0, 9),
    ("B", (0, 1), (27, 45, 18), {"interior": {3: 1, 5: 4}, "boundary": {2: 3}}, 0, 10),
    ("C", (0, 1), (31, 52, 21), {"interior": {3: 2, 5: 3, 6: 1}, "boundary": {2: 3}}, 0, 11),
    ("D", (4, 0), (38, 64, 26), {"interior": {3: 1, 5: 5}, "boundary": {2: 4}}, 0, 13),
    ("E", (0, 1), (32, 53, 21), {"interior": {3: 1, 5: 5}, "boundary": {2: 4}}, 0, 12),
    ("F", (4, 0), (32, 53, 21), {"interior": {2: 1, 5: 4, 6: 1}, "boundary": {2: 4}}, 0, 12),
    ("G", (0, 1), (29, 49, 20), {"interior": {5: 5}, "boundary": {2: 3}}, 1, 12),
    ("Gd", (0, 1), (20, 33, 13), {"interior": {5: 3, 6: 1}, "boundary": {2: 3}}, 1, 10),
    ("H", (1, 2), (33, 56, 23), {"interior": {5: 6}, "boundary": {2: 4}}, 1, 14),
    ("I", (1, 5), (25, 41, 16), {"interior": {5: 3}, "boundary": {2: 4, 4: 1}}, 0, 10),
    ("I", (5, 1), (22, 35, 13), {"interior": {5: 3, 6: 1}, "boundary": {2: 5}}, 0, 10),
    ("I2", (1, 5), (30, 50, 20), {"interior": {3: 2, 5: 4}, "boundary": {2: 4, 5: 1}}, 0, 11),
    ("I2", (5, 1), (24, 38, 14), {"interior": {5: 3, 7: 1}, "boundary": {2: 6}}, 0, 11),
    ("K", (4, 5), (24, 39, 15), {"interior": {5: 4}, "boundary": {2: 4}}, 0, 10),
    ("K2", (4, 5), (28, 46, 18), {"interior": {5: 4}, "boundary": {2: 4}}, 0, 11),
]


@pytest.mark.parametrize("name, site, vef, after, poles, strips", EXPECTED, ids=[f"{r}@{s}" for r, s, *_ in EXPECTED])
def test_rule_on_topology_0(name, site, vef, after, poles, strips):
    m = topology_0()
    apply_rule(m, LIB[name], site)
    assert summary(m) == vef
    assert census(m) == after
    assert len(m.poles()) == poles
    assert len(collect_strips(m)) == strips
    assert m.euler() == 0 and index_sum(m) == 0 and problems(m, euler=0, boundaries=2) == []


class TestSingleQuad:
    """Rules on a lone quad: nothing to propagate into, the counts are the rule's own."""

    @pytest.mark.parametrize("name, faces, vertices", [
        ("A", 2, 5), ("B", 3, 7), ("C", 6, 11), ("D", 9, 16), ("E", 6, 12), ("F", 6, 12),
        ("G", 5, 9), ("Gd", 2, 4), ("H", 8, 13), ("K", 2, 6), ("K2", 4, 9),
    ])
    def test_counts(self, name, faces, vertices):
        m = grid(1, 1)
        apply_rule(m, LIB[name], (0, 1))
        assert (m.number_of_faces(), m.number_of_vertices()) == (faces, vertices)
        assert problems(m, euler=1, boundaries=1) == []

    def test_two_face_rules_need_an_interior_edge(self):
        m = grid(1, 1)
        before = m.state()
        with pytest.raises(RuleRefused, match="boundary"):
            apply_rule(m, LIB["I"], (0, 1))
        assert m.state() == before


class TestGrid3x3:
    def test_k_doubles_the_strip_it_crosses(self):
        m = grid(3, 3)
        apply_rule(m, LIB["K"], (0, 1))  # splits the column strip crossing 0-1 through the grid
        assert m.number_of_faces() == 12 and census(m) == {"interior": {}, "boundary": {2: 4}}
        assert len(collect_strips(m)) == 7

    def test_j_collapses_a_row_and_keeps_the_corners(self):
        m = grid(3, 3)
        corner_xyz = m.xyz(0)
        apply_rule(m, LIB["J"], (0, 4))  # the bottom row of faces
        assert m.number_of_faces() == 6 and census(m) == {"interior": {}, "boundary": {2: 4}}
        assert m.xyz(0) == corner_xyz  # the merged vertex keeps the corner's key and position

    def test_e_on_a_grid_propagates_to_the_boundary(self):
        m = grid(3, 3)
        apply_rule(m, LIB["E"], (5, 6))  # the central quad
        assert census(m)["interior"] == {3: 1, 5: 1}
        assert problems(m, euler=1, boundaries=1) == []


class TestPropagationFailures:
    def test_e_alone_on_the_ring_fails_and_changes_nothing(self):
        m = topology_0()
        before = m.state()
        with pytest.raises(RuleRefused, match="propagation failed"):
            apply_rule(m, LIB["E"], (5, 6))  # a quad of the closed ring: 2 points meet 1
        assert m.state() == before

    def test_e_on_two_ring_quads_together_is_valid(self):
        # on the 4-quad ring (topology 2) the two E compensate each other (docs/algorithms.md §2.5)
        from topofind.engine.runner import Runner
        m = topology_0()
        Runner(LIB).run(m, "J@(0,4)-J@(14,15)-J@(12,16)-J@(12,13)")
        with pytest.raises(RuleRefused):
            apply_rule(m.copy(), LIB["E"], (0, 2))
        apply_batch(m, [(LIB["E"], (0, 2)), (LIB["E"], (12, 10))])
        assert census(m) == {"interior": {3: 2, 5: 2}, "boundary": {}}

    def test_stacked_rules_on_one_face_are_refused(self):
        m = topology_0()
        before = m.state()
        with pytest.raises(RuleRefused, match="5-gon"):
            apply_batch(m, [(LIB["K"], (4, 5)), (LIB["K"], (0, 1))])  # K@(4,5) put a point on face 0
        assert m.state() == before


class TestStripCollapse:
    def test_ring_collapse_puts_the_singularities_on_the_opening(self):
        m = topology_0()
        apply_rule(m, LIB["J"], (5, 8))
        assert m.number_of_faces() == 8
        assert census(m) == {"interior": {}, "boundary": {2: 4, 4: 4}}

    def test_two_opposite_radial_strips_would_pinch_the_opening(self):
        m = topology_0()
        apply_rule(m, LIB["J"], (8, 10))  # one radial strip: the opening becomes a triangle
        before = m.state()
        with pytest.raises(RuleRefused, match="pinch to 2 edges"):
            apply_rule(m, LIB["J"], (11, 9))
        assert m.state() == before

    def test_j_at_a_site_that_is_no_edge(self):
        with pytest.raises(RuleRefused, match="not a half-edge"):
            apply_rule(topology_0(), LIB["J"], (0, 19))

    def test_collapsing_the_strip_turning_around_a_pole_moves_the_pole(self):
        m = grid(2, 2)
        apply_rule(m, LIB["Gd"], (4, 5))  # centre vertex 4 becomes a pole of two pseudo-quads
        assert m.poles() == [4]
        apply_rule(m, LIB["J"], (4, 5))
        assert problems(m, euler=1, boundaries=1) == []


def test_keys_are_stable_and_new_keys_are_fresh():
    m = topology_0()
    top = m.next_vertex_key
    apply_rule(m, LIB["K"], (4, 5))
    assert all(v in m.vertex for v in range(20))  # K keeps every old vertex
    assert min(set(m.vertex) - set(range(20))) >= top


@pytest.mark.parametrize("mesh_factory", [lambda: grid(3, 3), topology_0, lambda: _with_pole_and_a()])
def test_enumeration_equals_matching_at_every_half_edge(mesh_factory):
    # the fast enumeration paths must find exactly the sites the rooted matcher accepts
    from topofind.engine.rewrite import NoMatch

    m = mesh_factory()
    for name, rule in LIB.items():
        if rule.is_polyedge_rule:
            continue  # its sites are polyedges, not half-edges (tests/engine/test_addition.py)
        fast = sorted(x.site for x in rule.matches(m))
        slow = []
        for u in m.halfedge:
            for v in m.halfedge[u]:
                if rule.edge_anchor and rule.is_strip_rule and u > v:
                    continue
                try:
                    rule.match(m, u, v)
                    slow.append((u, v))
                except NoMatch:
                    pass
        assert fast == sorted(slow), name


def _with_pole_and_a():
    m = topology_0()
    apply_rule(m, LIB["Gd"], (0, 1))
    apply_rule(m, LIB["A"], (14, 15))
    return m


def test_compiled_conditions_agree_with_the_reference_evaluator():
    from topofind.engine.rewrite import _evaluate, compile_condition
    from topofind.grammar import parse_rules

    conditions = [
        "valence(a) == 5 or corner(b)", "not adjacent(a, c) and not pole(a)", "boundary(a, b)",
        "interior(d) and valence(c) >= 4", "singular(a) or feature(b) or boundary(c)",
        "strip_length(a, b) > 2 and not closed_strip(b, c)", "same_strip(a, b, d, c)",
    ]
    m = _with_pole_and_a()
    quads = [f for f in m.face if len(m.face[f]) == 4]
    for text in conditions:
        rule = parse_rules(f'rule T "t" {{ match {{ face (a b c d); }} where {text}; '
                           f'replace {{ face (a b c d); }} }}', "t.rule")[0]
        fast = compile_condition(rule.where)
        for f in quads:
            cyc = m.face[f]
            for r in range(4):
                env = dict(zip("abcd", cyc[r:] + cyc[:r]))
                assert bool(fast(m, env)) == bool(_evaluate(rule.where, m, env)), (text, env)
