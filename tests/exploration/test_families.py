"""Families in studies: a [[design]] with a site-less sequence expands into its members, once,
deterministically, in the study's order; a family that cannot expand refuses the study at its line."""

import shutil
from pathlib import Path

import pytest

from topofind.engine.canonical import certificate
from topofind.engine.enumeration import enumerate_sequence
from topofind.engine.examples import topology_0
from topofind.engine.library import builtin_library
from topofind.errors import InputError
from topofind.exploration.families import FamilyTooLarge, expand_study, member_design_name
from topofind.exploration.pipeline import edit_coarse
from topofind.exploration.study import load_study, parse_study

HEAD = '[study]\nexample = "british-museum"\n'
DATA = Path(__file__).parents[1] / "data"


def study(*designs: str):
    return parse_study(HEAD + "".join(f"[[design]]\n{d}\n" for d in designs), "s.toml")


def expand(s):
    return expand_study(s, topology_0(), builtin_library())


def test_every_distinct_result_becomes_a_named_member_in_the_familys_place():
    s = expand(study('name = "base"', 'sequence = "J"\nenumerate = "all"', 'name = "after"\nsequence = "G@(0,1)"'))
    assert [(d.name, d.family) for d in s.designs] == [("base", ""), ("j-0000", "j"), ("j-0001", "j"),
                                                       ("j-0002", "j"), ("after", "")]
    assert all(d.expansion is None for d in s.designs)
    assert s.families == [{"name": "j", "sequence": "J", "enumerate": "all", "seed": None, "members": 3,
                           "where": "s.toml:5"}]
    # the members are the enumeration's distinct results, and each member's sequence (with its sites)
    # rebuilds its topology when a design's geometry stage applies it to the start
    library = builtin_library()
    expected = enumerate_sequence(topology_0(), "J", library)
    members = [d for d in s.designs if d.family]
    assert [d.sequence for d in members] == expected.histories
    rebuilt = [certificate(edit_coarse(topology_0(), d.sequence, library)) for d in members]
    assert rebuilt == [certificate(m) for m in expected.meshes] and len(set(rebuilt)) == 3


def test_a_study_without_families_is_returned_as_it_is():
    s = study('name = "0"', 'name = "1"\nsequence = "J@(0,4)"')
    assert expand(s) is s


def test_a_sample_is_reproducible_and_never_larger_than_the_space():
    s = study('name = "pair"\nsequence = "G-G"\nenumerate = 6\nseed = 4')
    first, again = expand(s), expand(s)
    assert [d.sequence for d in first.designs] == [d.sequence for d in again.designs]
    assert [d.name for d in first.designs] == [member_design_name("pair", i) for i in range(6)]
    library = builtin_library()
    assert len({certificate(edit_coarse(topology_0(), d.sequence, library)) for d in first.designs}) == 6
    # J has 3 distinct results on topology 0: a sample of 10 gives those 3, and its account says so
    small = expand(study('sequence = "J"\nenumerate = 10'))
    assert len(small.designs) == 3 and small.families[0]["members"] == 3 and small.families[0]["enumerate"] == 10
    assert {d.sequence for d in small.designs} == {d.sequence for d in expand(study('sequence = "J"\nenumerate = "all"')).designs}


def test_all_under_a_budget_that_cuts_the_space_refuses_the_study_at_its_line():
    with pytest.raises(FamilyTooLarge) as info:
        expand(study('name = "base"', 'sequence = "G-G"\nenumerate = "all"\nmax_attempts = 20'))
    message = str(info.value)
    assert message.startswith("s.toml:5: [[design]] g-g: family 'G-G': the enumeration was stopped by a budget "
                              "(max_attempts)")
    assert "enumerate = N for a sample" in message
    assert isinstance(info.value, InputError)  # exit 2
    # a budget large enough: the whole family
    assert len(expand(study('sequence = "G"\nenumerate = "all"\nmax_attempts = 1000')).designs) == 7


def test_a_family_that_cannot_expand_says_why_at_its_line():
    with pytest.raises(InputError, match=r"^s.toml:3: \[\[design\]\] q-j: sequence 'Q-J': .*unknown rule 'Q'"):
        expand(study('sequence = "Q-J"\nenumerate = "all"'))
    # a single quad: collapsing either of its strips would leave no face, so J never applies
    from topofind.engine.examples import grid

    with pytest.raises(InputError, match=r"the family 'J' is empty"):
        expand_study(study('sequence = "J"\nenumerate = "all"'), grid(1, 1), builtin_library())


def test_the_start_and_the_rules_default_to_the_studys(tmp_path):
    shutil.copy(DATA / "topology0_compas1.json", tmp_path / "start.json")
    (tmp_path / "study.toml").write_text('[study]\nstart = "start.json"\nsurface = "flat"\n'
                                         '[[design]]\nsequence = "J"\nenumerate = "all"\n')
    s = expand_study(load_study(tmp_path / "study.toml"))
    assert [d.sequence for d in s.designs] == ["J@(0,4)", "J@(8,9)", "J@(10,13)"]
    assert s.families[0]["where"] == f"{tmp_path / 'study.toml'}:4"
