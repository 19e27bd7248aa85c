"""`topofind explore`: the main job's command line, its outputs and its refusals."""

import csv
import json
import shutil
from pathlib import Path

import pytest

from topofind.cli import main

from support import write_study


def test_a_small_study_writes_every_output(tmp_path, capsys):
    write_study(tmp_path, designs=[("plain", ""), ("pole", "G@(0,1)"), ("wrong", "J@(0,99)")])
    out = tmp_path / "out"
    assert main(["explore", str(tmp_path / "study.toml"), "-o", str(out), "--executor", "serial"]) == 0
    printed = capsys.readouterr().out
    assert "2 of 3 designs complete" in printed and "design wrong: failed:" in printed
    assert f"report: {out / 'report.html'}" in printed
    for name in ("table.csv", "table.md", "gallery.png", "som.png", "report.html"):
        assert (out / name).stat().st_size > 0, name
    rows = list(csv.DictReader(open(out / "table.csv")))
    assert [r["design"] for r in rows] == ["plain", "pole", "wrong"]
    assert rows[2]["M1"] == "" and rows[2]["status"].startswith("failed:")
    assert float(rows[0]["M3"]) > 0
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "wrong" in html
    # a second run takes everything from the cache
    assert main(["explore", str(tmp_path / "study.toml"), "-o", str(out), "--executor", "serial"]) == 0
    assert "(0 stages computed, 6 from the cache)" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["explore"], "give a study file or --example british-museum"),
    (["explore", "x.toml", "--example", "british-museum"], "give a study file or --example british-museum"),
    (["explore", "missing.toml"], "missing.toml: cannot read"),
    (["explore", "--example", "british-museum", "--scheduler", "tcp://1.2.3.4:1"], "--scheduler is for --executor dask"),
    (["explore", "--example", "british-museum", "--executor", "dask"], "needs --scheduler"),
])
def test_refusals(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_an_output_folder_that_cannot_be_written_is_a_clear_error(tmp_path, capsys):
    write_study(tmp_path, designs=[("plain", "")])
    (tmp_path / "afile").write_text("not a folder")
    assert main(["explore", str(tmp_path / "study.toml"), "-o", str(tmp_path / "afile" / "out"), "--executor", "serial"]) == 2
    err = capsys.readouterr().err
    assert "output folder" in err and "Traceback" not in err
    assert main(["explore", str(tmp_path / "study.toml"), "--workers", "0"]) == 2
    assert "--workers must be at least 1" in capsys.readouterr().err


def test_the_british_museum_study_at_the_quick_density(tmp_path, capsys):
    """The paper's sixteen designs, all six metrics, end to end (at the coarse --quick density)."""
    out = tmp_path / "bm"
    assert main(["explore", "--example", "british-museum", "--quick", "--workers", "2", "-o", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "table.csv")))
    assert [r["design"] for r in rows] == [str(i) for i in range(16)]
    for r in rows:
        assert r["status"] == "ok", (r["design"], r["status"])
        assert all(float(r[k]) > 0 for k in ("C", "S", "L", "M1", "M2", "M3"))
        assert float(r["M1"]) < float(r["M3"])  # 4 thrust points need more steel than the whole boundary
    design12 = json.loads((out / "designs" / "12" / "design.json").read_text())
    assert design12["counts"]["poles"] == 4
    assert len(design12["thrust_points"]["M3"]) == 4
    assert len(design12["thrust_points"]["M2"]) == 8
    assert "Spearman" in (out / "report.html").read_text()
    for i in range(16):  # one truth per design: the frame files reproduce every record
        frame_agrees_with_the_record(out / "designs" / str(i), capsys)


def frame_agrees_with_the_record(folder, capsys):
    """``topofind frame`` on every frame file of a design reproduces its design.json (1e-9 relative)."""
    record = json.loads((folder / "design.json").read_text())
    for c, s in record["conditions"].items():
        if s["status"] != "ok":
            continue
        capsys.readouterr()
        assert main(["frame", str(folder / f"frame-{c}.json"), "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["mass"] / 1e3 == pytest.approx(s["mass"], rel=1e-9), c
        assert out["deflection"] == pytest.approx(s["deflection"], rel=1e-9), c
        assert out["utilisation"] == pytest.approx(s["utilisation"], rel=1e-9), c
        assert out["buckling_factor"] == pytest.approx(s["buckling_factor"], rel=1e-9), c
        assert out["deflection"] <= out["deflection_limit"] * (1 + 1e-9)
        sls = [v["deflection"] for k, v in out["combinations"].items() if k.startswith("SLS")]
        assert max(sls) == out["deflection"] and len(out["combinations"]) == 10
        for k, v in s["per_combination"].items():  # every combination as sizing saw it
            name, _, what = k.partition(" ")
            what = {"": "deflection", "buckling": "buckling_factor"}.get(what, what)
            assert out["combinations"][name][what] == pytest.approx(v, rel=1e-9), (c, k)


def test_every_design_writes_a_frame_model_that_topofind_frame_reads(tmp_path, capsys):
    write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    assert main(["explore", str(tmp_path / "study.toml"), "-o", str(out), "--executor", "serial"]) == 0
    frame_agrees_with_the_record(out / "designs" / "plain", capsys)
    assert main(["frame", str(out / "designs" / "plain" / "frame-M1.json")]) == 0
    text = capsys.readouterr().out
    assert "SLS0: deflection" in text and "ULS4: utilisation" in text and "(limit 60 mm)" in text


def test_the_progress_bar_counts_designs_and_stages():
    from topofind.cli.explore import _Progress

    with _Progress(2, ["M1"], enabled=True) as bar:
        for stage, design in (("geometry", "a"), ("geometry", "b"), ("M1", "a")):
            bar(stage, design, "done")
        counts = {t.description: t.completed for t in bar.bar.tasks}
        bar("M1", "b", "failed")
        final = {t.description: t.completed for t in bar.bar.tasks}
    assert counts == {"designs": 1, "geometry": 2, "M1": 1}
    assert final == {"designs": 2, "geometry": 2, "M1": 2} and bar.failed == 1


# ------------------------------------------------------------------------------- families

FAMILY_STUDY = """[study]
name = "family"
start = "start.json"
surface = "flat"
[densify]
density = 2
[structure.conditions]
M1 = "boundary"
[[design]]
name = "base"
[[design]]
name = "same"
sequence = "J@(8,9)"
[[design]]
sequence = "J"
"""


def family_study(folder, family='enumerate = "all"'):
    """Topology 0 (flat, 2 x 2 dense quads per coarse quad), a plain design, one with a member's
    sequence, and the family of every strip collapse J (3 distinct results)."""
    shutil.copy(Path(__file__).parents[1] / "data" / "topology0_compas1.json", folder / "start.json")
    (folder / "study.toml").write_text(FAMILY_STUDY + family + "\n")
    return folder / "study.toml"


def test_a_family_is_explored_as_its_members_end_to_end(tmp_path, capsys):
    study, out = family_study(tmp_path), tmp_path / "out"
    assert main(["explore", str(study), "-o", str(out), "--executor", "serial"]) == 0
    printed = capsys.readouterr().out
    assert "study 'family': 5 designs" in printed
    assert "family j: J, every distinct result: 3 designs j-0000 .. j-0002" in printed
    assert "5 of 5 designs complete" in printed
    rows = list(csv.DictReader(open(out / "table.csv")))
    assert [(r["design"], r["family"]) for r in rows] == [("base", ""), ("same", ""), ("j-0000", "j"),
                                                           ("j-0001", "j"), ("j-0002", "j")]
    assert all(r["status"] == "ok" and float(r["M1"]) > 0 for r in rows)
    records = {r["design"]: json.loads((out / "designs" / r["design"] / "design.json").read_text()) for r in rows}
    assert [records[f"j-000{i}"]["sequence"] for i in range(3)] == ["J@(0,4)", "J@(8,9)", "J@(10,13)"]
    assert records["j-0001"]["family"] == "j" and records["same"]["family"] == ""
    # a member is a design like any other: the plain design of its sequence shares its stages
    assert rows[1]["M1"] == rows[3]["M1"] and rows[1]["C"] == rows[3]["C"]
    assert len({r["M1"] for r in rows}) == 4
    html = (out / "report.html").read_text()
    assert "<h2>Families</h2>" in html and "3: j-0000 … j-0002" in html
    from topofind.viewer.report import report_data

    data = report_data(out)
    assert [r["family"] for r in data["rows"]] == ["", "", "j", "j", "j"]
    assert data["metrics"] == ["C", "S", "L", "M1"] and set(data["designs"]) == {r["design"] for r in rows}
    # the expansion is deterministic: a second run names the same members and takes all from the cache
    assert main(["explore", str(study), "-o", str(out), "--executor", "serial"]) == 0
    assert "(0 stages computed, 10 from the cache)" in capsys.readouterr().out
    assert list(csv.DictReader(open(out / "table.csv"))) == rows


@pytest.mark.parametrize("family, message", [
    ('sequence = "G-G"\nenumerate = "all"\nmax_attempts = 30', "study.toml:14: [[design]] g-g: family 'G-G': the "
     "enumeration was stopped by a budget (max_attempts)"),
    ('sequence = "J-Q"\nenumerate = "all"', "study.toml:14: [[design]] j-q: sequence 'J-Q': sequence:1:3: unknown "
     "rule 'Q'"),
    ('sequence = "J@(0,4)"\nenumerate = 3', "study.toml:16: [[design]] j-0-4: enumerate expands the steps without a site"),
    ('sequence = "J"\nenumerate = -2', "study.toml:16: [[design]] j: enumerate = -2: expected \"all\""),
])
def test_a_family_that_cannot_expand_refuses_the_study_and_writes_nothing(tmp_path, capsys, family, message):
    text = FAMILY_STUDY.rsplit('sequence = "J"', 1)[0] + family  # the last [[design]] replaced
    study = family_study(tmp_path)
    study.write_text(text + "\n")
    out = tmp_path / "out"
    assert main(["explore", str(study), "-o", str(out), "--executor", "serial"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()
