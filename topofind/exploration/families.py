"""Families in studies: a ``[[design]]`` with a site-less sequence expanded into its members.

A study's design ``sequence = "J"`` with ``enumerate = "all"`` stands for every distinct result
of the sequence on the study's start topology (``enumerate = N``: a reproducible sample of N,
drawn with ``seed``). `expand_study` replaces each family by its members, once, before any design
runs: member ``i`` is the design ``NAME-000i`` (``NAME`` the family's name; the folder
``designs/NAME-000i/``) whose sequence is the member's sequence *with* its sites, and whose
``family`` is ``NAME``. A member then runs through the same pipeline and cache as any design:
a plain design with the same sequence shares its cached stages.

The expansion is deterministic: `topofind.engine.family.expand_family` gives the members in the
enumeration's order (frontier order, then site classes in canonical order), or the seeded
sample's. A budget (``max_attempts``, ``time_limit``) that cuts an ``"all"`` family refuses the
study (`topofind.engine.family.FamilyTooLarge`): a family is all of its space or a sample, never
whatever came first. A time limit can make a sample smaller on a slower machine; an attempt
budget cannot.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> from topofind.engine.library import builtin_library
>>> from topofind.exploration.study import parse_study
>>> study = parse_study('''
... [study]
... example = "british-museum"
... [[design]]
... name = "base"
... [[design]]
... sequence = "J"
... enumerate = "all"
... ''', "mine.toml")
>>> [(d.name, d.expansion.enumerate) for d in study.designs if d.expansion]
[('j', 'all')]
>>> expanded = expand_study(study, topology_0(), builtin_library())
>>> [(d.name, d.sequence, d.family) for d in expanded.designs]
[('base', '', ''), ('j-0000', 'J@(0,4)', 'j'), ('j-0001', 'J@(8,9)', 'j'), ('j-0002', 'J@(10,13)', 'j')]
>>> expanded.families
[{'name': 'j', 'sequence': 'J', 'enumerate': 'all', 'seed': None, 'members': 3, 'where': 'mine.toml:6'}]
"""

from __future__ import annotations

import dataclasses
import re

from topofind.engine.family import FamilyTooLarge, expand_family
from topofind.errors import InputError

from .study import MAX_NAME, NAME, Design, Study

__all__ = ["expand_study", "member_design_name", "FamilyTooLarge"]


def member_design_name(family: str, index: int) -> str:
    """The design name (and folder) of a family's member: ``"g-g-j", 7 -> "g-g-j-0007"``.

    A flat name rather than the engine's ``g-g-j/0007``: one folder per design under
    ``designs/``, like every other design (the ``family`` column groups them).
    """
    return f"{family}-{index:04d}"


def _members(design: Design, start, library) -> list[Design]:
    """The members of one family, in the expansion's order (raises `InputError` naming its line)."""
    from topofind.formats.topofind_json import mesh_from_dict, mesh_to_dict

    spec = design.expansion
    where = f"{spec.where}: [[design]] {design.name}"
    # the start exactly as a design's geometry stage reads it (its JSON), so the sites match
    mesh = mesh_from_dict(mesh_to_dict(start), "start topology")
    try:
        found = list(expand_family(mesh, library, design.sequence, enumerate=spec.enumerate, seed=spec.seed,
                                   max_attempts=spec.max_attempts, time_limit=spec.time_limit))
    except FamilyTooLarge as exc:
        raise FamilyTooLarge(f"{where}: {exc}") from None
    except InputError as exc:  # an unknown rule, a lizard in a bracket: nothing to expand
        raise InputError(f"{where}: sequence {design.sequence!r}: {exc}") from None
    if not found:
        raise InputError(f"{where}: the family {design.sequence!r} is empty: no attempt of its steps applies "
                         "to the start topology")
    out = []
    for i, (sequence, _) in enumerate(found):
        name = member_design_name(design.name, i)
        if len(name) > MAX_NAME or not re.fullmatch(NAME, name):
            raise InputError(f"{where}: member {i} would be named {name!r}, longer than {MAX_NAME} characters: "
                             "give the family a shorter name")
        out.append(Design(name, sequence, family=design.name))
    return out


def _account(design: Design, members: list[Design]) -> dict:
    """What the report and the command line say of a family."""
    spec = design.expansion
    return {"name": design.name, "sequence": design.sequence, "enumerate": spec.enumerate,
            "seed": None if spec.enumerate == "all" else spec.seed, "members": len(members), "where": spec.where}


def expand_study(study: Study, start=None, library=None) -> Study:
    """The study with each family replaced by its members, in place (a study without families is
    returned as it is).

    Parameters
    ----------
    study : Study
    start : QuadMesh, optional
        The start topology (default: built from the study, as `topofind.exploration.run.explore`
        builds it).
    library : dict of rule name to CompiledRule, optional
        The study's rules (default: the built-in ones and the study's ``rules_dirs``).

    Returns
    -------
    Study
        A copy whose ``designs`` are plain designs and members, and whose ``families`` holds one
        account per family: ``name``, ``sequence``, ``enumerate``, ``seed`` (None for "all"),
        ``members`` (fewer than ``enumerate`` when the space, or a budget, gave fewer) and
        ``where`` (its ``file:line``).

    Raises
    ------
    FamilyTooLarge
        A budget cut an ``enumerate = "all"`` family.
    InputError
        A family names an unknown rule, is empty, or its members' names are too long; a member's
        name is a design's name already.
    """
    if not any(d.expansion is not None for d in study.designs):
        return study
    if start is None:
        from .run import start_topology

        start, _ = start_topology(study)
    if library is None:
        from .pipeline import rule_library

        library = rule_library(study.rules_dirs)
    designs, accounts = [], []
    for d in study.designs:
        if d.expansion is None:
            designs.append(d)
            continue
        members = _members(d, start, library)
        designs += members
        accounts.append(_account(d, members))
    seen: dict[str, Design] = {}
    for d in designs:  # the study file refused these names already; a member past -9999 could still meet one
        other = seen.setdefault(d.name.lower(), d)
        if other is not d:
            raise InputError(f"{study.path}: design {d.name!r} of family {d.family!r} has the name of design "
                             f"{other.name!r}: rename one")
    return dataclasses.replace(study, designs=designs, families=[*study.families, *accounts])
