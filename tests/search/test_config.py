from dataclasses import replace

import pytest

from topofind.errors import InputError
from topofind.search.config import parse_search_table, strip_search_table
from topofind.search.study_file import load_search_study

STUDY = '[study]\nexample = "british-museum"\n'


def test_defaults_without_a_table():
    cfg = parse_search_table(STUDY, "s.toml")
    assert (cfg.alphabet, cfg.max_steps, cfg.objectives, cfg.population, cfg.max_faces) == (None, 6, ("S", "M2"), 20, None)
    assert (cfg.extend, cfg.screen) == (None, None)  # the sampler's defaults
    assert (cfg.for_sampler("nsga2").extend, cfg.for_sampler("nsga2").screen, cfg.for_sampler("nsga2").probe) == (0.5, 16, 2)
    assert (cfg.for_sampler("random").extend, cfg.for_sampler("random").screen) == (0.0, 0)
    assert (cfg.probe, cfg.for_sampler("random").probe) == (None, 0)
    assert replace(cfg, screen=0).for_sampler("nsga2").probe == 0  # nothing screened, nothing probed
    assert cfg.for_sampler("nsga2").neighbours == 0 and cfg.for_sampler("tpe").neighbours == 0  # off by default
    assert replace(cfg, neighbours=20).for_sampler("nsga2").neighbours == 20


def test_every_key():
    cfg = parse_search_table(STUDY + '[search]\nalphabet = ["G", "J"]\nmax_steps = 3\nobjectives = ["C", "M3"]\n'
                             'population = 8\nextend = 0.25\nscreen = 4\nprobe = 3\nneighbours = 7\nseed_with_study = false\n'
                             '[search.constraints]\nmax_faces = 40\n', "s.toml")
    assert (cfg.alphabet, cfg.max_steps, cfg.objectives, cfg.population, cfg.extend, cfg.screen, cfg.seed_with_study,
            cfg.max_faces) == (("G", "J"), 3, ("C", "M3"), 8, 0.25, 4, False, 40)
    assert parse_search_table(STUDY + '[search]\nextend = 1\n', "s.toml").extend == 1.0
    assert (cfg.probe, cfg.neighbours) == (3, 7)


@pytest.mark.parametrize("table, message", [
    ('[search]\nmax_steps = "4"\n', r"s.toml:5: \[search\] max_steps = '4' has the wrong type"),
    ('[search]\nmax_steps = 0\n', r"s.toml:5: \[search\] max_steps must be between 1 and 20"),
    ('[search]\nobjectives = []\n', r"s.toml:5: \[search\] objectives = \[\]: a non-empty list"),
    ('[search]\nalphabet = ["G", "G"]\n', r"s.toml:5: \[search\] alphabet .*distinct"),
    ('[search]\npopulation = 1\n', r"s.toml:5: \[search\] population must be at least 2"),
    ('[search]\nextend = 1.5\n', r"s.toml:5: \[search\] extend must be a share between 0 and 1, got 1.5"),
    ('[search]\nextend = true\n', r"s.toml:5: \[search\] extend = True has the wrong type: expected a number"),
    ('[search]\n[search.constraints]\nmax_face = 3\n', r"s.toml:6: \[search.constraints\] has an unknown key 'max_face'"),
    ('[search]\n[search.constraints]\nmax_faces = 0\n', r"s.toml:6: .*max_faces must be at least 1"),
    ('[search]\n[search.constraints]\ntwo_colourable = 1\n', r"s.toml:6: .*two_colourable = 1 has the wrong type"),
])
def test_bad_keys_name_the_file_and_line(table, message):
    with pytest.raises(InputError, match=message):
        parse_search_table(STUDY + "\n" + table, "s.toml")


def test_the_study_parser_reads_the_file_without_the_table(tmp_path):
    text = STUDY + '[search]\nmax_steps = 2\n[search.constraints]\nmax_faces = 9\n[[design]]\nname = "a"\n'
    assert strip_search_table(text).count("\n") == text.count("\n")  # line numbers kept
    (tmp_path / "s.toml").write_text(text)
    study, cfg = load_search_study(tmp_path / "s.toml")
    assert [d.name for d in study.designs] == ["a"] and cfg.max_steps == 2 and cfg.max_faces == 9
