"""Running rule sequences: a Runner with limits and stop reasons, and exhaustive enumeration.

`Runner.run` applies a sequence whose every step names its site, batch by batch (each bracket
propagated once), and stops with a reason, in the manner of egg's Runner:

* ``"completed"``: every step applied;
* ``"refused"``: a step could not apply (the report says which, and why);
* ``"step_limit"`` / ``"face_limit"``: a limit was reached before the end.

With ``atomic=True`` (the default) a run that does not complete leaves the mesh exactly as it was.

`enumerate_sequence` explores steps without sites: each such step is tried at every site where
its rule matches, and the results are deduplicated up to isomorphism, with a cap.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> runner = Runner(builtin_library())
>>> report = runner.run(topology_0(), "J@(8,9)")
>>> report.stop_reason, report.mesh.number_of_faces()
('completed', 8)
>>> result = enumerate_sequence(topology_0(), "J", builtin_library())
>>> result.count  # the ring, an outer strip, a radial strip (refused: it would pinch the opening)
2
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from topofind.errors import InputError, RuleRefused
from topofind.grammar.sequence import Batch, Sequence, parse_sequence

from .apply import ApplyResult, apply_batch
from .isomorphism import TopologySet
from .mesh import QuadMesh
from .rewrite import CompiledRule, NoMatch

__all__ = ["Runner", "RunReport", "Enumeration", "enumerate_sequence", "resolve_sequence"]


@dataclass
class RunReport:
    mesh: QuadMesh
    sequence: Sequence
    applied: list[ApplyResult] = field(default_factory=list)
    stop_reason: str = "completed"
    message: str = ""
    failed_step: int | None = None  # index of the batch that stopped the run


def resolve_sequence(sequence: str | Sequence, library: dict[str, CompiledRule]) -> Sequence:
    """Parse a sequence and check that every rule it names exists."""
    seq = parse_sequence(sequence) if isinstance(sequence, str) else sequence
    for batch in seq.steps:
        for step in batch.items:
            if step.lizard is not None:
                if len(batch.items) > 1:
                    raise InputError(f"sequence:1:{step.column}: a lizard step L[...] cannot share a bracket with other steps")
                continue
            if step.rule not in library:
                known = ", ".join(sorted(library))
                raise InputError(f"sequence:1:{step.column}: unknown rule '{step.rule}' (known rules: {known})")
    return seq


class Runner:
    """Apply rule sequences with limits.

    Parameters
    ----------
    library : dict of rule name to CompiledRule
    step_limit : int
        Maximum number of batches applied in one run.
    face_limit : int
        Stop when the mesh would exceed this many faces.
    """

    def __init__(self, library: dict[str, CompiledRule], step_limit: int = 10_000, face_limit: int = 1_000_000):
        self.library = library
        self.step_limit = step_limit
        self.face_limit = face_limit

    def run(self, mesh: QuadMesh, sequence: str | Sequence, atomic: bool = True) -> RunReport:
        """Apply ``sequence`` to ``mesh`` in place; every step must name its site."""
        seq = resolve_sequence(sequence, self.library)
        for batch in seq.steps:
            for step in batch.items:
                if step.site is None:
                    raise InputError(
                        f"sequence:1:{step.column}: step '{step.rule}' names no site; give one as "
                        f"{step.rule}@(u,v), or enumerate every site with `topofind enumerate`"
                    )
        report = RunReport(mesh, seq)
        try:
            with mesh.transaction():
                for i, batch in enumerate(seq.steps):
                    if i >= self.step_limit:
                        report.stop_reason, report.message = "step_limit", f"stopped after {i} steps (step limit)"
                        break
                    if mesh.number_of_faces() > self.face_limit:
                        report.stop_reason = "face_limit"
                        report.message = f"stopped after {i} steps: {mesh.number_of_faces()} faces exceed the limit {self.face_limit}"
                        break
                    try:
                        if batch.items[0].lizard is not None:
                            report.applied.append(_walk_lizard(mesh, batch.items[0]))
                            continue
                        steps = [(self.library[s.rule], s.site) for s in batch.items]
                        report.applied.append(apply_batch(mesh, steps))
                    except RuleRefused as exc:
                        report.stop_reason, report.failed_step = "refused", i
                        report.message = f"step {i + 1} ({batch}) refused: {exc}"
                        break
                if atomic and report.stop_reason != "completed":
                    raise _Abort()
        except _Abort:
            pass
        return report


class _Abort(Exception):
    pass


def _walk_lizard(mesh: QuadMesh, step) -> ApplyResult:
    """A lizard step L[...]@(u,v): the walk, with its refusals as `RuleRefused`."""
    from topofind.errors import RewriteError

    from .lizard import run_lizard

    v0, f0 = mesh.number_of_vertices(), mesh.number_of_faces()
    try:
        run_lizard(mesh, step.lizard, step.site)
    except RewriteError as exc:
        raise RuleRefused(str(exc), "lizard") from None
    return ApplyResult((("L", step.site),), 0, mesh.number_of_vertices() - v0, mesh.number_of_faces() - f0)


@dataclass
class Enumeration:
    """Distinct topologies reachable by a sequence (up to isomorphism)."""

    meshes: list[QuadMesh]
    histories: list[str]  # the concrete sequence (with sites) that produced each mesh
    count: int
    capped: bool
    attempts: int
    refused: int


def _batch_choices(batch: Batch, rules: dict[str, CompiledRule], mesh: QuadMesh):
    """Every concrete list of (rule, site) for a batch; steps without a site range over matches."""
    options = []
    for step in batch.items:
        rule = rules[step.rule]
        if step.site is not None:
            options.append([(rule, step.site)])
        else:
            options.append([(rule, m.site) for m in rule.matches(mesh)])
    for combo in itertools.product(*options):
        if len(combo) > 1 and len({s for _, s in combo}) < len(combo):
            continue  # the same site twice in one batch
        yield list(combo)


def enumerate_sequence(
    mesh: QuadMesh,
    sequence: str | Sequence,
    library: dict[str, CompiledRule],
    max_results: int = 1000,
    max_attempts: int = 100_000,
) -> Enumeration:
    """Apply a sequence at every site of its site-less steps; keep the distinct results.

    The mesh given is not modified. Each level of the sequence is deduplicated up to isomorphism
    before the next is explored, so symmetric sites are not explored twice.
    """
    seq = resolve_sequence(sequence, library)
    frontier: list[tuple[QuadMesh, str]] = [(mesh.copy(), "")]
    attempts = refused = 0
    capped = False
    for batch in seq.steps:
        found = TopologySet()
        nxt: list[tuple[QuadMesh, str]] = []
        for current, history in frontier:
            for combo in _batch_choices(batch, library, current):
                if attempts >= max_attempts or len(nxt) >= max_results:
                    capped = True
                    break
                attempts += 1
                candidate = current.copy()
                try:
                    apply_batch(candidate, combo)
                except (RuleRefused, NoMatch):
                    refused += 1
                    continue
                if found.add(candidate):
                    label = " + ".join(f"{r.name}@({s[0]},{s[1]})" for r, s in combo)
                    label = label if len(combo) == 1 else f"[{label}]"
                    nxt.append((candidate, f"{history}-{label}" if history else label))
        frontier = nxt
        if not frontier:
            break
    return Enumeration(
        [m for m, _ in frontier], [h for _, h in frontier], len(frontier), capped, attempts, refused
    )
