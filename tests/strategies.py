"""Hypothesis strategies for coarse quad meshes: grids, annuli, topology 0, and random edits."""

from __future__ import annotations

from hypothesis import strategies as st

from topofind.engine.examples import annulus, grid, topology_0


@st.composite
def base_meshes(draw):
    """A small valid coarse mesh: a grid, an annulus or the paper's topology 0."""
    kind = draw(st.sampled_from(["grid", "annulus", "topology0"]))
    if kind == "grid":
        return grid(draw(st.integers(1, 4)), draw(st.integers(1, 4)))
    if kind == "annulus":
        return annulus(draw(st.integers(3, 6)), draw(st.integers(1, 3)))
    return topology_0()


def halfedges(mesh):
    return sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])


@st.composite
def edited_meshes(draw, library, max_steps: int = 3):
    """A base mesh after a few random rule applications (refused ones are skipped)."""
    from topofind.engine import apply_rule
    from topofind.errors import RuleRefused

    mesh = draw(base_meshes())
    names = sorted(library)
    for _ in range(draw(st.integers(0, max_steps))):
        rule = library[draw(st.sampled_from(names))]
        site = draw(st.sampled_from(halfedges(mesh)))
        try:
            apply_rule(mesh, rule, site)
        except RuleRefused:
            pass
        if mesh.number_of_faces() > 400:
            break
    return mesh


@st.composite
def rule_sequences(draw, start, max_rules=6, strip_grammar=False):
    """A valid sequence of up to ``max_rules`` rules from topology 0, applied one by one (refused
    applications are skipped, so every kept step applied)."""
    from topofind.engine import apply_rule
    from topofind.engine.library import builtin_library
    from topofind.errors import RewriteError, RuleRefused

    library = builtin_library()
    # The paper's grammar (A-K and its utilities), with ``strip_grammar`` also S and Jb. Left out:
    # the rules that change the topology (an opening, a handle: boundaries no domain curve pins).
    names = sorted(set(library) - {"Open", "Handle"} - (set() if strip_grammar else {"S", "Jb"}))
    mesh = start.copy()
    for _ in range(draw(st.integers(1, max_rules))):
        rule = library[draw(st.sampled_from(names))]
        site = draw(st.sampled_from(sorted((u, v) for u in mesh.halfedge for v in mesh.halfedge[u])))
        try:
            apply_rule(mesh, rule, site)
        except (RuleRefused, RewriteError):
            pass
        if mesh.number_of_faces() > 300:
            break
    return mesh
