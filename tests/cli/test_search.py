"""`topofind search`: a small search from the command line, and its refusals (exit 2, nothing written)."""

import csv

import pytest

from topofind.cli import main

from support import write_study

SEARCH = '[search]\nalphabet = ["G", "J"]\nmax_steps = 2\nobjectives = ["S", "M1"]\npopulation = 3\n'


def with_search_table(tmp_path, table=SEARCH, designs=None):
    write_study(tmp_path, designs=designs)
    path = tmp_path / "study.toml"
    path.write_text(path.read_text() + "\n" + table)
    return path


def test_a_small_search_writes_its_outputs_and_resumes(tmp_path, capsys):
    study = with_search_table(tmp_path)
    out = tmp_path / "out"
    argv = ["search", str(study), "-o", str(out), "--executor", "serial", "--quick", "--budget"]
    assert main(argv + ["5"]) == 0
    printed = capsys.readouterr().out
    assert "5 evaluations (0 resumed" in printed and f"report: {out / 'report.html'}" in printed
    rows = list(csv.DictReader(open(out / "front.csv")))
    assert rows and set(rows[0]) >= {"design", "sequence", "S", "M1", "status", "certificate"}
    assert main(argv + ["7"]) == 0  # a larger budget goes on from the storage
    assert "7 evaluations (5 resumed" in capsys.readouterr().out


@pytest.mark.parametrize("extra, table, message", [
    (["--objectives", "S,Q"], SEARCH, "objective 'Q' is not computed by the study"),
    (["--objectives", "M2"], SEARCH, "objective 'M2' is not computed by the study"),  # the study has M1 and M3
    (["--objectives", "two_colourable"], SEARCH, "objective 'two_colourable' is not computed by the study"),
    ([], SEARCH.replace('["G", "J"]', '["G", "Z"]'), "alphabet: unknown rule 'Z'"),
    (["--alphabet", "G,Z"], SEARCH, "--alphabet: .*unknown rule 'Z'"),
    (["--alphabet", "G,G"], SEARCH, "--alphabet 'G,G': a comma-separated list of distinct names"),
    (["--alphabet", "G,L[atxa]"], SEARCH, r"--alphabet: .*L\[atxa\]: lizard string 'atxa': letter 3 'x' is unknown"),
    (["--alphabet", "G,L[tt]"], SEARCH, r"--alphabet: .*L\[tt\] adds no strip"),
    (["--budget", "0"], SEARCH, "--budget '0': expected a positive whole number"),
    (["--budget", "many"], SEARCH, "--budget 'many': expected a positive whole number"),
    (["--storage", "nosuchdb://x"], SEARCH, "--storage nosuchdb://x: cannot open the storage"),
    ([], SEARCH.replace("max_steps = 2", "max_steps = 0"), "study.toml:.*max_steps must be between 1 and 20"),
    (["--extend", "1.5"], SEARCH, "--extend 1.5: expected a share between 0 and 1"),
    (["--extend", "0.5", "--sampler", "tpe"], SEARCH, r"extend = 0.5 shapes NSGA-II's children; the sampler is tpe"),
    ([], SEARCH + "extend = -0.1\n", r"study.toml:.*\[search\] extend must be a share between 0 and 1"),
    (["--screen", "-1"], SEARCH, "--screen -1: expected between 0 and 1000 candidates per child"),
    (["--screen", "8", "--sampler", "random"], SEARCH, r"screen = 8 chooses NSGA-II's children; the sampler is random"),
    ([], SEARCH + "screen = 5000\n", r"study.toml:.*\[search\] screen must be between 0 and 1000"),
    ([], SEARCH + "screen = 0.5\n", r"study.toml:.*\[search\] screen = 0.5 has the wrong type: expected an integer"),
    (["--probe", "-2"], SEARCH, "--probe -2: expected between 0 and 1000 candidates per child"),
    (["--probe", "3", "--screen", "0"], SEARCH, r"probe = 3 probes the screened candidates .*not screened \(screen = 0\)"),
    (["--probe", "3", "--sampler", "tpe"], SEARCH, r"probe = 3 probes the screened candidates .*not screened \(tpe\)"),
    ([], SEARCH + "probe = 2000\n", r"study.toml:.*\[search\] probe must be between 0 and 1000"),
    (["--neighbours", "-1"], SEARCH, "--neighbours -1: expected between 0 and 1000 probes per generation"),
    (["--neighbours", "5", "--probe", "0"], SEARCH, r"neighbours = 5 are probed beside .*this search does not probe"),
    (["--neighbours", "5", "--sampler", "random"], SEARCH, r"neighbours = 5 are probed beside .*this search does not probe"),
    ([], SEARCH + "neighbours = 2000\n", r"study.toml:.*\[search\] neighbours must be between 0 and 1000"),
])
def test_bad_input_is_refused_with_nothing_written(extra, table, message, tmp_path, capsys):
    study = with_search_table(tmp_path, table)
    out = tmp_path / "out"
    assert main(["search", str(study), "-o", str(out), "--executor", "serial", *extra]) == 2
    err = capsys.readouterr().err
    assert pytest.importorskip("re").search(message, err), err
    assert not out.exists()


def test_a_seed_design_that_does_not_apply_is_refused(tmp_path, capsys):
    study = with_search_table(tmp_path, designs=[("plain", ""), ("wrong", "J@(0,99)")])
    out = tmp_path / "out"
    assert main(["search", str(study), "-o", str(out), "--executor", "serial"]) == 2
    assert "seed design wrong" in capsys.readouterr().err and not out.exists()
    # without seeding, the study's designs are not used
    assert main(["search", str(study), "-o", str(out), "--executor", "serial", "--budget", "2",
                 "--no-seed-designs"]) == 0
