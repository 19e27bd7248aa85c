"""Propagation: the quad-split fast path makes exactly what the general Coons re-gridding makes."""

import pytest

from topofind.engine import propagation
from topofind.engine.enumeration import apply_choice, batch_choices, enumerate_sequence
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.engine.mesh import MeshError, QuadMesh
from topofind.errors import RuleRefused
from topofind.grammar.sequence import parse_sequence

LIBRARY = builtin_library()


def ordered_state(m: QuadMesh):
    """`QuadMesh.state` with the dictionaries' orders too (iteration order drives later steps)."""
    return (m.state(), list(m.vertex), list(m.face), [(u, list(n.items())) for u, n in m.halfedge.items()])


def one_hanging_quad(h: int) -> tuple[QuadMesh, int]:
    """Two quads side by side; a vertex hangs at cycle index ``h`` of the left one (0..4)."""
    m = grid(2, 1)
    f = 0
    cycle = m.face[f]
    u, v = cycle[h - 1], cycle[h % 4]  # the side that will carry the vertex at index h
    x = m.add_vertex(tuple((a + b) / 2 for a, b in zip(m.xyz(u), m.xyz(v))))
    m.insert_on_side(f, u, v, [x])
    # rotate the cycle so that the hanging vertex sits at index h
    c = m.face[f]
    k = c.index(x)
    m.face[f] = c[(k - h) % 5:] + c[: (k - h) % 5]
    return m, f


@pytest.mark.parametrize("h", range(5))
def test_split_quad_equals_the_general_case(h):
    fast, f = one_hanging_quad(h)
    general = fast.copy()
    assert len(fast.face[f]) == 5 and fast.face[f].index(next(iter(fast.hanging[f]))) == h
    touched_fast = propagation._split_quad(fast, f, fast.face[f], h)
    touched_general = propagation._coons_regrid(general, f)
    assert touched_fast == touched_general
    assert ordered_state(fast) == ordered_state(general)
    assert propagation.propagate(fast, touched_fast) == propagation.propagate(general, touched_general)
    assert ordered_state(fast) == ordered_state(general)


def _apply_every_choice(meshes, sequence_step):
    out = []
    batch = parse_sequence(sequence_step).steps[0]
    for m in meshes:
        for combo in batch_choices(batch, LIBRARY, m, prune=False)[0]:
            c = m.copy()
            try:
                apply_choice(c, combo, atomic=False)
            except (RuleRefused, MeshError, propagation.PropagationError) as e:
                out.append(type(e).__name__)
                continue
            out.append(ordered_state(c))
    return out


def test_rules_give_the_same_meshes_with_and_without_the_fast_path(monkeypatch):
    starts = [topology_0(), grid(3, 4)] + enumerate_sequence(topology_0(), "G", LIBRARY).meshes[:4]
    for step in ("G", "H", "K", "I"):
        with_fast = _apply_every_choice(starts, step)
        monkeypatch.setattr(propagation, "_regrid_face", propagation._coons_regrid)
        without = _apply_every_choice(starts, step)
        monkeypatch.undo()
        assert with_fast == without, step
        assert any(not isinstance(s, str) for s in with_fast)


@pytest.mark.parametrize("h", range(5))
def test_split_quad_in_a_transaction_journals_the_same_split_and_rolls_back(h):
    journalled, f = one_hanging_quad(h)
    raw, before = journalled.copy(), journalled.copy()
    propagation._split_quad(raw, f, raw.face[f], h)  # no journal: the inlined writes
    with pytest.raises(RuntimeError):
        with journalled.transaction():
            propagation._split_quad(journalled, f, journalled.face[f], h)
            assert ordered_state(journalled) == ordered_state(raw)
            raise RuntimeError("roll back")
    assert journalled.state() == before.state()


def test_attempts_without_a_journal_make_the_meshes_of_the_journalled_primitives():
    """Enumeration applies rules to copies without a journal (the inlined writes of
    `_split_quad_raw`, `QuadMesh._add_point`); inside a transaction the same rules take the
    journalled primitives. Both give the same meshes, dictionary orders included."""
    starts = [topology_0(), grid(3, 4)] + enumerate_sequence(topology_0(), "G", LIBRARY).meshes[:3]
    for step in ("G", "H", "K", "I", "J", "A", "E"):
        batch = parse_sequence(step).steps[0]
        applied = 0
        for m in starts:
            for combo in batch_choices(batch, LIBRARY, m, prune=False)[0]:
                raw, journalled = m.copy(), m.copy()
                try:
                    apply_choice(raw, combo, atomic=False)
                except (RuleRefused, MeshError, propagation.PropagationError):
                    raw = None
                try:
                    with journalled.transaction():
                        apply_choice(journalled, combo, atomic=False)
                        state = ordered_state(journalled)
                except (RuleRefused, MeshError, propagation.PropagationError):
                    state = None
                assert (raw is None) == (state is None), (step, combo)
                if raw is not None:
                    assert ordered_state(raw) == state, (step, combo)
                    applied += 1
        assert applied, step
