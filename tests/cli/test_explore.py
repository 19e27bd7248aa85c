"""`topofind explore`: the main job's command line, its outputs and its refusals."""

import csv
import json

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


def test_every_design_writes_a_frame_model_that_topofind_frame_reads(tmp_path, capsys):
    write_study(tmp_path, designs=[("plain", "")])
    out = tmp_path / "out"
    assert main(["explore", str(tmp_path / "study.toml"), "-o", str(out), "--executor", "serial"]) == 0
    record = json.loads((out / "designs" / "plain" / "design.json").read_text())
    capsys.readouterr()
    assert main(["frame", str(out / "designs" / "plain" / "frame-M1.json"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    # the model is the sized design under ULS0: its mass is the design's M1
    assert result["mass"] / 1e3 == pytest.approx(record["M1"], rel=1e-9)
    assert result["buckling_factor"] > 1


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
