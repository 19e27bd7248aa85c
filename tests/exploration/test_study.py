"""The study file: what it accepts, and how it refuses (file, line, key)."""

import pytest

from topofind.errors import InputError
from topofind.examples.table1 import TABLE_1
from topofind.exploration.study import british_museum_study, load_study, parse_study

MINIMAL = '[study]\nexample = "british-museum"\n[[design]]\nname = "0"\n'


def refusal(text: str) -> str:
    with pytest.raises(InputError) as info:
        parse_study(text, "s.toml")
    return str(info.value)


def test_the_shipped_study_is_the_papers_table_1():
    study = british_museum_study()
    sequences = {d.name: d.sequence for d in study.designs}
    assert [d.name for d in study.designs] == [str(i) for i in range(16)]
    assert sequences["0"] == ""
    for number, sequence in TABLE_1:
        assert sequences[str(number)] == sequence
    # designs 7 and 8: D four times on topology 3, two orientations
    assert sequences["7"].startswith("J@(5,8)-[D@") and sequences["8"].startswith("J@(5,8)-[D@")
    assert sequences["7"] != sequences["8"]
    assert study.conditions == {"M1": "boundary", "M2": "corners+midpoints", "M3": "corners"}
    assert study.metric_names == ["C", "S", "L", "M1", "M2", "M3"]
    assert study.reference == "paper-table-2" and study.renumber == "topology-0"
    assert study.thickness == 0.040 and study.deflection_limit == 0.060


def test_defaults_are_the_shipped_studys():
    s = parse_study(MINIMAL, "s.toml")
    assert (s.name, s.target_length, s.pattern, s.utilisation, s.D_max) == ("s", 3.5, "quad", "linear", 2.0)
    shipped = british_museum_study()
    for key in ("target_length", "quick_target_length", "pattern", "relax_iterations", "damping", "planarity",
                "thickness", "deflection_limit", "utilisation", "D_max", "conditions"):
        assert getattr(s, key) == getattr(shipped, key), key
    assert s.condition_names == ["M1", "M2", "M3"]


def test_an_unknown_key_names_its_line_and_table():
    text = MINIMAL + '[densify]\ntarget_length = 2.0\nspacing = 4\n'
    assert refusal(text) == ("s.toml:7: [densify] has an unknown key 'spacing' "
                             "(known: target_length, density, quick_target_length)")


def test_a_uniform_density_instead_of_a_target_length():
    s = parse_study(MINIMAL + '[densify]\ndensity = 6\n', "s.toml")
    assert s.density == 6
    assert "choose one" in refusal(MINIMAL + '[densify]\ntarget_length = 2.0\ndensity = 4\n')
    assert "at least 1" in refusal(MINIMAL + '[densify]\ndensity = 0\n')


def test_the_table_can_show_some_fabrication_metrics():
    s = parse_study(MINIMAL + '[metrics]\nfabrication = ["S", "C"]\n', "s.toml")
    assert s.metric_names == ["S", "C", "M1", "M2", "M3"]
    assert "distinct names among C, S, L" in refusal(MINIMAL + '[metrics]\nfabrication = ["C", "X"]\n')


def test_the_table_can_show_the_topology_metrics():
    s = parse_study(MINIMAL + '[metrics]\ntopology = ["two_colourable", "strips_to_delete"]\nstrips_to_delete_max = 3\n',
                    "s.toml")
    assert s.metric_names == ["C", "S", "L", "two_colourable", "strips_to_delete", "M1", "M2", "M3"]
    assert s.strips_to_delete_max == 3 and s.settings()["strips_to_delete_max"] == 3
    assert parse_study(MINIMAL, "s.toml").topology == [] and "topology" not in parse_study(MINIMAL, "s.toml").settings()
    assert refusal(MINIMAL + '[metrics]\ntopology = ["colourable"]\n').startswith(
        "s.toml:6: [metrics] topology = ['colourable']: a list of distinct names among two_colourable, strips_to_delete")
    assert "s.toml:6: [metrics] strips_to_delete_max must be between 0 and 6" in refusal(
        MINIMAL + '[metrics]\nstrips_to_delete_max = -1\n')
    assert "a condition name is a word that is not a column" in refusal(
        MINIMAL + '[structure.conditions]\ntwo_colourable = "boundary"\n')


def test_a_wrong_type_names_its_line():
    text = '[study]\nexample = "british-museum"\n[relax]\niterations = "many"\n[[design]]\nname = "0"\n'
    message = refusal(text)
    assert message.startswith("s.toml:4: [relax] iterations = 'many' has the wrong type")


def test_a_bad_design_key_names_the_design_and_line():
    text = MINIMAL + '[[design]]\nname = "1"\nsequense = "G@(0,1)"\n'
    assert refusal(text) == ("s.toml:7: [[design]] 2 has an unknown key 'sequense' "
                             "(known: name, sequence, enumerate, seed, max_attempts, time_limit)")


def test_a_sequence_with_bad_syntax_is_refused_at_its_line():
    text = MINIMAL + '[[design]]\nname = "1"\nsequence = "G@(0,1"\n'
    message = refusal(text)
    assert message.startswith("s.toml:7: [[design]] 1: ")


@pytest.mark.parametrize("text, expected", [
    ('[study]\nname = "x"\n[[design]]\nname = "0"\n', "needs one of example, domain or start"),
    ('[study]\nexample = "sydney"\n[[design]]\nname = "0"\n', "s.toml:2: [study] example = 'sydney'"),
    (MINIMAL + '[structure]\nthickness = -0.04\n', "s.toml:6: [structure] thickness must be a positive number"),
    (MINIMAL + '[structure]\nutilisation = "plastic"\n', "expected one of linear, ec3"),
    (MINIMAL + '[pattern]\noperator = "twist"\n', "unknown operator 'twist'"),
    (MINIMAL + '[structure.conditions]\nM2 = "middles"\n', "s.toml:6: [structure.conditions] M2 = 'middles'"),
    (MINIMAL + '[structure.conditions]\nM4 = [[1, 2, 3]]\n', "M4: expected a named thrust or a non-empty list"),
    (MINIMAL + '[[design]]\nname = "0"\n', "name '0' is used twice"),
    ('[study]\nexample = "british-museum"\n', "lists no [[design]]"),
    ('[study]\nexample = "british-museum"\n[plot]\ncolour = 1\n[[design]]\n', "s.toml:3: unknown table [plot]"),
    ('[study\nexample = 1', "not valid TOML"),
    (MINIMAL + '[structure.conditions]\nstatus = "boundary"\n', "'status': a condition name is a word that is not a column"),
    (MINIMAL + '[structure.conditions]\nD_M1 = "boundary"\n', "'D_M1': a condition name"),
    (MINIMAL + '[structure.conditions]\nM2 = [[0, nan]]\n', "non-empty list of finite [x, y] points"),
    (MINIMAL + '[structure]\nD_max = 0.05\n', "s.toml:6: [structure] D_max = 0.05 m must exceed twice the wall thickness"),
    ('design = []\n[study]\nexample = "british-museum"\n', "lists no [[design]]"),
    ('design = [1, 2]\n[study]\nexample = "british-museum"\n', "designs are an array of tables"),
    ('[study]\nexample = "british-museum"\n[[design]]\n', "s.toml:3: [[design]] 1 has no name"),
    (MINIMAL + '[[design]]\nname = "' + "x" * 101 + '"\n', "use up to 100 letters"),
    (MINIMAL + '[[design]]\nname = "A"\n[[design]]\nname = "a"\n', "name 'a' is used twice (letter case aside)"),
    ('[study]\nname = "../up"\nexample = "british-museum"\n[[design]]\nname = "0"\n', "s.toml:2: [study] name '../up'"),
    ('[study]\nexample = "british-museum"\nspacing = inf\n[[design]]\nname = "0"\n', "spacing must be a positive number"),
])
def test_refusals(text, expected):
    assert expected in refusal(text)


def test_paths_are_relative_to_the_study_file(tmp_path):
    (tmp_path / "mesh.json").write_text("{}")
    study = tmp_path / "s.toml"
    study.write_text('[study]\nstart = "mesh.json"\nsurface = "flat"\n[[design]]\nname = "a"\n')
    assert load_study(study).start == str((tmp_path / "mesh.json").resolve())
    study.write_text('[study]\nstart = "missing.json"\nsurface = "flat"\n[[design]]\nname = "a"\n')
    with pytest.raises(InputError, match=r"s.toml:2: \[study\] start = 'missing.json': no such file"):
        load_study(study)


def test_plan_points_as_thrust():
    s = parse_study(MINIMAL + '[structure.conditions]\nM1 = "boundary"\nends = [[0, -51.1], [0, 46]]\n', "s.toml")
    assert s.conditions == {"M1": "boundary", "ends": [[0.0, -51.1], [0.0, 46.0]]}
    assert s.metric_names == ["C", "S", "L", "M1", "ends"]


def test_a_study_without_a_surface_says_flat_or_is_refused(tmp_path):
    (tmp_path / "mesh.json").write_text("{}")
    study = tmp_path / "s.toml"
    study.write_text('[study]\nstart = "mesh.json"\n[[design]]\nname = "a"\n')
    with pytest.raises(InputError, match=r's.toml:1: \[study\] gives no surface: .* surface = "flat"'):
        load_study(study)
    study.write_text('[study]\nstart = "mesh.json"\nsurface = "flat"\n[[design]]\nname = "a"\n')
    flat = load_study(study)
    assert flat.flat and flat.surface is None and flat.source == {}
    assert "example" in refusal('[study]\nexample = "british-museum"\nsurface = "flat"\n[[design]]\nname = "0"\n')


def test_condition_names_only_dodge_the_tables_columns():
    """Conditions are a nested mapping of the record: only the CSV's column scheme limits their names."""
    s = parse_study(MINIMAL + '[structure.conditions]\ncounts = "boundary"\nseconds = "corners"\n', "s.toml")
    assert s.condition_names == ["counts", "seconds"]


# ------------------------------------------------------------------------------- families


def test_a_family_is_a_design_with_a_site_less_sequence_and_enumerate():
    s = parse_study(MINIMAL + '[[design]]\nsequence = "G-G-J"\nenumerate = "all"\n'
                    '[[design]]\nname = "poles"\nsequence = "[G@(0,1)+G]"\nenumerate = 12\nseed = 7\n'
                    'max_attempts = 500\ntime_limit = 2.5\n', "s.toml")
    plain, every, sample = s.designs
    assert plain.expansion is None and plain.family == ""
    assert (every.name, every.sequence, every.expansion.enumerate, every.expansion.seed) == ("g-g-j", "G-G-J", "all", 0)
    assert every.expansion.where == "s.toml:5"  # the line of its [[design]], for the expansion's messages
    assert (sample.name, sample.expansion.enumerate, sample.expansion.seed) == ("poles", 12, 7)
    assert (sample.expansion.max_attempts, sample.expansion.time_limit) == (500, 2.5)
    assert s.families == []  # accounts come with the expansion


@pytest.mark.parametrize("design, expected", [
    ('sequence = "J@(0,4)"\nenumerate = "all"', "s.toml:7: [[design]] j-0-4: enumerate expands the steps without a site, "
     "and 'J@(0,4)' has a site at every step (it is one design)"),
    ('enumerate = "all"', "s.toml:6: [[design]] 2: enumerate expands a sequence with a step without a site, and this "
     "design has no sequence"),
    ('sequence = "J"\nenumerate = 0', 's.toml:7: [[design]] j: enumerate = 0: expected "all" (every distinct result) '
     "or a positive integer"),
    ('sequence = "J"\nenumerate = "some"', "s.toml:7: [[design]] j: enumerate = 'some': expected \"all\""),
    ('sequence = "J"\nenumerate = 2.5', 's.toml:7: [design] enumerate = 2.5 has the wrong type: expected "all" or a '
     "positive integer"),
    ('sequence = "J"\nenumerate = true', "s.toml:7: [design] enumerate = True has the wrong type"),
    ('sequence = "J"\nenumerate = "all"\nseed = 3', 's.toml:8: [[design]] j: seed draws a sample: it goes with '
     'enumerate = N, not "all"'),
    ('sequence = "J"\nseed = 3', 's.toml:7: [[design]] 2: seed is for a family: it goes with enumerate = "all" or N'),
    ('sequence = "J"\nenumerate = 4\nmax_attempts = 0', "s.toml:8: [[design]] j: max_attempts must be a positive "
     "integer, got 0"),
    ('sequence = "J"\nenumerate = 4\ntime_limit = nan', "s.toml:8: [[design]] j: time_limit must be a positive "
     "number of seconds, got nan"),
    ('sequence = "J-"\nenumerate = "all"', "s.toml:6: [[design]] j: sequence:1:"),
    ('name = "' + "f" * 96 + '"\nsequence = "J"\nenumerate = "all"', "s.toml:6: [[design]] name 'fff"),
    ('name = "0"\nsequence = "J"\nenumerate = "all"', "s.toml:6: [[design]] name '0' is used twice"),
])
def test_a_bad_family_is_refused_at_its_line(design, expected):
    assert refusal(MINIMAL + "[[design]]\n" + design + "\n").startswith(expected)


def test_a_familys_name_leaves_room_for_its_members_numbers():
    message = refusal(MINIMAL + '[[design]]\nname = "' + "f" * 96 + '"\nsequence = "J"\nenumerate = "all"\n')
    assert "use up to 95 letters, digits" in message and "with -NNNN for each member" in message
    parse_study(MINIMAL + '[[design]]\nname = "' + "f" * 95 + '"\nsequence = "J"\nenumerate = "all"\n', "s.toml")


def test_two_unnamed_families_of_one_slug_or_a_design_named_as_a_member_are_refused():
    twice = MINIMAL + '[[design]]\nsequence = "G-G"\nenumerate = "all"\n[[design]]\nsequence = "[G+G]"\nenumerate = 3\n'
    assert refusal(twice) == "s.toml:8: [[design]] name 'g-g' is used twice (letter case aside): give the family a name"
    member = MINIMAL + '[[design]]\nname = "J-0002"\n[[design]]\nsequence = "J"\nenumerate = "all"\n'
    assert refusal(member) == "s.toml:6: [[design]] name 'J-0002' is that of a member of the family 'j': rename one"
    # a name that only looks alike is fine
    parse_study(MINIMAL + '[[design]]\nname = "j-2"\n[[design]]\nsequence = "J"\nenumerate = "all"\n', "s.toml")


def test_a_number_beyond_python_s_digit_limit_is_an_input_error():
    """tomllib raises a plain ValueError for it (found by the CLI fuzz test): a clear message, exit 2."""
    with pytest.raises(InputError, match="s.toml: not valid TOML: a number has more than"):
        parse_study("[study]\nname = 1" + "9" * 5000 + "\n", "s.toml")


def test_a_study_nested_too_deeply_is_an_input_error():
    with pytest.raises(InputError, match="s.toml: not valid TOML: nested too deeply"):
        parse_study("[study]\nx = " + "[" * 100000 + "]" * 100000 + "\n", "s.toml")
