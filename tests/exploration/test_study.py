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
    assert refusal(text) == "s.toml:7: [[design]] 2 has an unknown key 'sequense' (known: name, sequence)"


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
