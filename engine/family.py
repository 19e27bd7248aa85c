"""Families: a site-less sequence expanded into its distinct results, for design studies.

A study's ``[[design]]`` with ``sequence = "G-G-J"`` and ``enumerate = "all"`` (or a number, for
a sample) stands for a family of designs: `expand_family` yields each distinct result with the
sequence (with sites) that made it, and `member_name` names it ``g-g-j/0007``.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> family = list(expand_family(topology_0(), builtin_library(), "J"))
>>> [(member_name("J", i), seq) for i, (seq, _) in enumerate(family)]
[('j/0000', 'J@(0,4)'), ('j/0001', 'J@(8,9)'), ('j/0002', 'J@(10,13)')]
>>> len(list(expand_family(topology_0(), builtin_library(), "G-G", enumerate=5, seed=1)))
5
"""

from __future__ import annotations

import re
from typing import Iterator

from topofind.errors import InputError

from .enumeration import MemorySink, enumerate_sequence, sample_sequence
from .mesh import QuadMesh

__all__ = ["expand_family", "member_name", "FamilyTooLarge"]


class FamilyTooLarge(InputError):
    """``enumerate = "all"`` over a space that a budget cut: the family would be partial."""


def member_name(sequence: str, index: int) -> str:
    """``"G-G-J", 7 -> "g-g-j/0007"``: the family's slug and the member's number."""
    slug = re.sub(r"[^a-z0-9]+", "-", str(sequence).lower()).strip("-")
    return f"{slug}/{index:04d}"


def expand_family(
    mesh: QuadMesh,
    library: dict,
    sequence: str,
    enumerate: str | int = "all",
    seed: int = 0,
    max_attempts: int | None = None,
    time_limit: float | None = None,
) -> Iterator[tuple[str, QuadMesh]]:
    """The members of a family: ``(sequence with sites, mesh)`` for each distinct result.

    Parameters
    ----------
    mesh : QuadMesh
        The start (not modified).
    library : dict of rule name to CompiledRule
    sequence : str
        A sequence with site-less steps.
    enumerate : "all" or int
        Every distinct result (in the enumeration's order), or a reproducible sample of that many.
    seed : int
        The sample's seed.
    max_attempts, time_limit : optional
        Budgets. With ``"all"`` a budget that cuts the space raises `FamilyTooLarge` (a family
        is all of it or a sample, never whatever came first); a sample stops short instead.

    Raises
    ------
    FamilyTooLarge
        ``"all"`` and a budget stopped the enumeration.
    InputError
        An unknown rule, or ``enumerate`` neither "all" nor a positive integer.
    """
    if enumerate == "all":
        sink = MemorySink()
        result = enumerate_sequence(mesh, sequence, library, max_attempts=max_attempts, time_limit=time_limit, sink=sink)
        if not result.exhaustive:
            raise FamilyTooLarge(
                f"family {sequence!r}: the enumeration was stopped by a budget ({result.stop_reason}) at level "
                f"{result.cut_level + 1}; give enumerate = N for a sample of N designs"
            )
        yield from zip(result.histories, result.meshes)
        return
    if isinstance(enumerate, bool) or not isinstance(enumerate, int) or enumerate < 1:
        raise InputError(f"family {sequence!r}: enumerate must be \"all\" or a positive integer, got {enumerate!r}")
    for result, member in sample_sequence(mesh, sequence, library, enumerate, seed=seed,
                                          max_attempts=max_attempts, time_limit=time_limit):
        yield result.sequence, member
