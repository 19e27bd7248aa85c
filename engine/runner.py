"""Running rule sequences: a Runner with limits and stop reasons, and exhaustive enumeration.

`Runner.run` applies a sequence whose every step names its site, batch by batch (each bracket
propagated once), and stops with a `StopReason`, in the manner of egg's Runner:

* ``COMPLETED``: every step applied;
* ``REFUSED``: a step could not apply (the report says which, and why: ``report.refusal``);
* ``STEP_LIMIT`` / ``FACE_LIMIT``: a limit was reached before the end.

With ``atomic=True`` (the default) a run that does not complete leaves the mesh exactly as it was.

`enumerate_sequence` (defined in `enumeration`, re-exported here) explores steps without sites:
each such step is tried at one site per symmetry class, and the results are deduplicated by
their exact certificate.

Examples
--------
>>> from topofind.engine.examples import grid, topology_0
>>> from topofind.engine.library import builtin_library
>>> runner = Runner(builtin_library())
>>> report = runner.run(topology_0(), "J@(5,8)")  # the ring around the opening: (5, 8) is one of its rungs
>>> report.stop_reason is StopReason.COMPLETED, report.mesh.number_of_faces()
(True, 8)
>>> refused = runner.run(grid(1, 1), "J@(0,1)")  # the only strip: the boundary would pinch
>>> refused.stop_reason.value, refused.refusal.value, refused.failed_step
('refused', 'collapse', 0)
>>> result = enumerate_sequence(topology_0(), "J", builtin_library())
>>> result.count  # the ring, an outer strip, a radial strip (the opening becomes a triangle)
3
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from topofind.errors import InputError, Refusal, RuleRefused
from topofind.grammar.sequence import Sequence, parse_sequence

from .apply import ApplyResult, apply_batch
from .mesh import QuadMesh
from .rewrite import CompiledRule

__all__ = ["Runner", "RunReport", "StopReason", "Enumeration", "enumerate_sequence", "resolve_sequence"]


class StopReason(StrEnum):
    """Why a `Runner` run stopped."""

    COMPLETED = "completed"
    REFUSED = "refused"
    STEP_LIMIT = "step_limit"
    FACE_LIMIT = "face_limit"


@dataclass
class RunReport:
    """What a `Runner` run did: the batches applied, why it stopped, and where."""

    mesh: QuadMesh
    sequence: Sequence
    applied: list[ApplyResult] = field(default_factory=list)
    stop_reason: StopReason = StopReason.COMPLETED
    message: str = ""
    failed_step: int | None = None  # index of the batch that stopped the run
    refusal: Refusal | None = None  # why that batch was refused (REFUSED only)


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
                        report.stop_reason, report.message = StopReason.STEP_LIMIT, f"stopped after {i} steps (step limit)"
                        break
                    if mesh.number_of_faces() > self.face_limit:
                        report.stop_reason = StopReason.FACE_LIMIT
                        report.message = f"stopped after {i} steps: {mesh.number_of_faces()} faces exceed the limit {self.face_limit}"
                        break
                    try:
                        if batch.items[0].lizard is not None:
                            report.applied.append(_walk_lizard(mesh, batch.items[0]))
                            continue
                        steps = [(self.library[s.rule], s.site) for s in batch.items]
                        report.applied.append(apply_batch(mesh, steps))
                    except RuleRefused as exc:
                        report.stop_reason, report.failed_step, report.refusal = StopReason.REFUSED, i, exc.kind
                        report.message = f"step {i + 1} ({batch}) refused: {exc}"
                        break
                if atomic and report.stop_reason is not StopReason.COMPLETED:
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
        raise RuleRefused(str(exc), Refusal.LIZARD) from None
    return ApplyResult((("L", step.site),), 0, mesh.number_of_vertices() - v0, mesh.number_of_faces() - f0)


from .enumeration import Enumeration, enumerate_sequence  # noqa: E402 - re-exported, defined there
