"""`topofind design`: one design through the whole pipeline, and refusals that write nothing."""

from __future__ import annotations

import json

from topofind.cli import main


def test_british_museum_design_end_to_end(tmp_path, capsys):
    cfg = tmp_path / "bm.toml"
    cfg.write_text('[design]\nname = "bm"\nexample = "british-museum"\ntarget_length = 4.0\n'
                   'patterns = ["ambo"]\nrelax_iterations = 3\nformfind = true\n')
    out = tmp_path / "out"
    assert main(["design", str(cfg), "-o", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    for stem in ["coarse", "dense", "dense-relaxed", "pattern-ambo", "pattern-ambo-relaxed", "thrust"]:
        assert f"{stem}.json" in names and f"{stem}.png" in names
    dense = json.loads((out / "dense-relaxed.json").read_text())
    assert len(dense["vertices"]) > 100 and len(dense["faces"]) > 100


def test_unknown_key_is_named_and_nothing_is_written(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text('[design]\nexample = "british-museum"\ntarget_lenght = 2.0\n')
    out = tmp_path / "out"
    assert main(["design", str(cfg), "-o", str(out)]) == 2
    assert "target_lenght" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == [cfg]


def test_wrong_type_and_failed_stage_leave_nothing(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text('[design]\nexample = "british-museum"\ntarget_length = "long"\n')
    assert main(["design", str(cfg), "-o", str(tmp_path / "o1")]) == 2
    assert "wrong type" in capsys.readouterr().err
    cfg.write_text('[design]\nexample = "british-museum"\ntarget_length = 4.0\nsequence = "K@(0,19)"\n')
    assert main(["design", str(cfg), "-o", str(tmp_path / "o2")]) == 2
    assert not (tmp_path / "o2").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".o2")]


def test_relaxed_design_lies_on_the_williams_surface_with_corners_kept(tmp_path, capsys):
    import numpy as np

    from topofind.examples.british_museum import british_museum_surface

    cfg = tmp_path / "bm.toml"
    cfg.write_text('[design]\nexample = "british-museum"\ntarget_length = 4.0\npatterns = []\n'
                   'relax_iterations = 5\nformfind = false\n')
    out = tmp_path / "out"
    assert main(["design", str(cfg), "-o", str(out)]) == 0
    before = json.loads((out / "dense.json").read_text())
    after = json.loads((out / "dense-relaxed.json").read_text())
    xyz = np.asarray(after["vertices"])
    z = british_museum_surface().height(xyz[:, :2])
    assert np.max(np.abs(z - xyz[:, 2])) < 1e-9
    plan = np.asarray(before["vertices"])[:, :2]
    for cx, cy in [(-36.625, -51.125), (36.625, -51.125), (-36.625, 46.025), (36.625, 46.025)]:
        i = int(np.argmin(np.hypot(plan[:, 0] - cx, plan[:, 1] - cy)))
        assert np.allclose(xyz[i, :2], plan[i], atol=1e-12) and np.hypot(*(plan[i] - (cx, cy))) < 1e-6


def test_design_and_explore_share_the_pipeline(tmp_path, capsys):
    """`design` runs the stages of a study's design (the edited boundary refitted on the domain,
    as explore does): the same sequence and settings give the same relaxed dense mesh."""
    import numpy as np

    from topofind.exploration.pipeline import GeometryTask, run_geometry
    from topofind.exploration.source import resolve_source, start_topology
    from topofind.formats.topofind_json import mesh_to_dict

    cfg = tmp_path / "bm.toml"
    cfg.write_text('[design]\nexample = "british-museum"\nsequence = "G@(0,2)"\ntarget_length = 6.0\n'
                   'patterns = []\nrelax_iterations = 3\nformfind = false\n')
    out = tmp_path / "out"
    assert main(["design", str(cfg), "-o", str(out)]) == 0
    assert "coarse-edited.json" in capsys.readouterr().out
    start, _, _ = start_topology(resolve_source(example="british-museum"))
    geo = run_geometry(GeometryTask(start=mesh_to_dict(start), sequence="G@(0,2)", source={"example": "british-museum"},
                                    target_length=6.0, relax_iterations=3))
    relaxed = json.loads((out / "dense-relaxed.json").read_text())
    assert np.array_equal(np.asarray(relaxed["vertices"]), geo.vertices)
    assert relaxed["faces"] == geo.faces


def test_a_design_refused_by_its_rules_is_bad_input_and_writes_nothing(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    for sequence, message in (("Q@(0,2)", "unknown rule 'Q'"), ("J@(0,99)", "stage 'rules' refused: sequence 'J@(0,99)'")):
        cfg.write_text(f'[design]\nexample = "british-museum"\nsequence = "{sequence}"\n')
        assert main(["design", str(cfg), "-o", str(tmp_path / "o")]) == 2
        assert message in capsys.readouterr().err
        assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
