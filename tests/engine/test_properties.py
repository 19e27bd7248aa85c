"""Property tests: every rule application keeps a valid quad mesh, or changes nothing.

After every step: quads and pseudo-quads only, manifold, chi and the boundary count unchanged
(or changed exactly as the rule declares), index sum = chi; a refused application leaves the mesh bit-for-bit unchanged.
"""

from hypothesis import given, note
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from topofind.engine import apply_rule, boundary_loops, index_sum, problems
from topofind.engine.library import builtin_library
from topofind.errors import RuleRefused

from strategies import base_meshes, edited_meshes, halfedges

LIBRARY = builtin_library()
NAMES = sorted(LIBRARY)


class RandomEditing(RuleBasedStateMachine):
    """Random rules at random sites of random valid coarse meshes."""

    @initialize(mesh=base_meshes())
    def start(self, mesh):
        self.mesh = mesh
        self.euler = mesh.euler()
        self.boundaries = len(boundary_loops(mesh))

    @rule(data=st.data(), name=st.sampled_from(NAMES))
    def apply_random_rule(self, data, name):
        if self.mesh.number_of_faces() > 300:
            return
        site = data.draw(st.sampled_from(halfedges(self.mesh)), label="site")
        before = self.mesh.state()
        try:
            apply_rule(self.mesh, LIBRARY[name], site)
            note(f"applied {name}@{site}")
            changes = LIBRARY[name].rule.changes  # Open and Handle declare their change of topology
            if changes is not None:
                self.euler += changes.euler
                self.boundaries += changes.boundaries
        except RuleRefused as exc:
            note(f"refused {name}@{site}: {exc}")
            assert self.mesh.state() == before, "a refused rule changed the mesh"

    @invariant()
    def quad_valid_manifold_and_topology_kept(self):
        found = problems(self.mesh, euler=self.euler, boundaries=self.boundaries)
        assert not found, [p.message for p in found]
        assert index_sum(self.mesh) == self.euler


TestRandomEditing = RandomEditing.TestCase


@given(edited_meshes(LIBRARY))
def test_random_sequences_give_valid_meshes(mesh):
    assert problems(mesh) == []
    assert index_sum(mesh) == mesh.euler()
