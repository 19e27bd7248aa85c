"""Outputs of a finished study (topofind.exploration.report, .fidelity): table, gallery, map, page.

All records are synthetic and written inline: the report is a pure function of them.
"""

from __future__ import annotations

import csv
import math
import re

import numpy as np
import pytest

from topofind.exploration.fidelity import fidelity, fidelity_markdown
from topofind.exploration.records import DesignRecord, SizingResult, Status
from topofind.exploration.report import (
    column_stats,
    draw_gallery,
    draw_study_som,
    rank_values,
    table_markdown,
    write_report,
    write_report_html,
    write_table_csv,
    write_table_md,
)
from topofind.som import paper_table2

METRICS = ["C", "S", "L", "M1", "M2", "M3"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


# --------------------------------------------------------------------------------- fixtures


def grid(nx: int, ny: int, width: float = 73.25, height: float = 97.15, wobble: float = 0.0, seed: int = 0):
    """Vertices and edges of an ``nx`` x ``ny`` grid of points in plan (``2 nx ny - nx - ny`` edges)."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(-width / 2, width / 2, nx), np.linspace(-height / 2, height / 2, ny),
                       indexing="ij")
    x, y = x + wobble * rng.normal(size=x.shape), y + wobble * rng.normal(size=y.shape)
    vertices = np.column_stack([x.ravel(), y.ravel(), np.full(x.size, 20.0)])
    idx = np.arange(nx * ny).reshape(nx, ny)
    edges = np.vstack([np.column_stack([idx[:-1].ravel(), idx[1:].ravel()]),
                       np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])])
    return vertices.tolist(), edges.tolist()


def _status(text):
    kind, _, message = text.partition(": ")
    return Status(kind), message


def record(label, *, C=0.01, S=0.1, L=8.0, L_relative=0.27, M1=700.0, M2=1500.0, M3=2400.0,
           status="ok", sequence="G@(0,1)", pattern_n=6, geometry=True):
    """One design record in the study's format."""
    kind, message = _status(status)
    conditions = {m: SizingResult(m, Status.OK if v is not None else Status.INFEASIBLE,
                                  "" if v is not None else "too slender", mass=v, D=0.3, governing="deflection",
                                  deflection=0.06, utilisation=0.5, buckling_factor=4.2, evaluations=8)
                  for m, v in (("M1", M1), ("M2", M2), ("M3", M3))}
    rec = DesignRecord(str(label), sequence, kind, message, metrics={"C": C, "S": S, "L": L, "L_relative": L_relative},
                       conditions=conditions, counts={"coarse_vertices": 20, "coarse_faces": 12},
                       files={"coarse": f"designs/{label:0>2}/coarse.json",
                              "pattern": f"designs/{label:0>2}/pattern.json"},
                       seconds={"geometry": 0.4, "M1": 3.1})
    if geometry:
        cv, ce = grid(4, 5)
        pv, pe = grid(pattern_n, pattern_n, wobble=0.1)
        corners = [0, pattern_n - 1, pattern_n * (pattern_n - 1), pattern_n * pattern_n - 1]
        rec.coarse = {"vertices": cv, "edges": ce, "singular": [5, 6], "poles": [0]}
        rec.pattern = {"vertices": pv, "edges": pe, "singular": [7],
                       "thrust_points": {"M2": corners + [1, 2, 3, 4], "M3": corners}}
    return rec


def failed(label, reason="relaxation diverged"):
    return DesignRecord(str(label), "J@(3,4)", Status.FAILED, reason, seconds={"geometry": 0.1})


def paper_records(scale=(1.0,) * 6):
    """The paper's 16 designs as records, each metric scaled by a factor."""
    data, labels, _ = paper_table2()
    out = []
    for label, row in zip(labels, data):
        values = dict(zip(METRICS, (float(v) * s for v, s in zip(row, scale))))
        out.append(record(label, L_relative=float(row[2]), **values, geometry=False))
    return out


def summary(reference=None, **extra):
    return {"name": "test-study", "metrics": METRICS, "reference": reference,
            "units": {"C": "-", "S": "-", "L": "m", "M1": "t", "M2": "t", "M3": "t"},
            "settings": {"density": {"target_length": 1.5}, "pattern": "quad", "rules": ["a", "b"]},
            "seconds": 83.5, "workers": 2, **extra}


def is_png(path) -> bool:
    import matplotlib.image as mpimg

    with open(path, "rb") as fh:
        if fh.read(8) != PNG_MAGIC:
            return False
    img = mpimg.imread(path)
    return img.ndim == 3 and img.shape[0] > 50 and img.shape[1] > 50


def table_rows(md: str) -> dict[str, list[str]]:
    """Markdown table rows by their first cell."""
    rows = {}
    for line in md.splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            rows[cells[0]] = cells[1:]
    return rows


# ---------------------------------------------------------------------------- ranks, stats


def test_ranks_lowest_is_one_ties_share_the_smaller_rank_missing_unranked():
    assert rank_values([0.3, 0.1, 0.2]) == [3, 1, 2]
    assert rank_values([5.0, 2.0, 5.0, 1.0, 5.0]) == [3, 2, 3, 1, 3]
    assert rank_values([None, 2.0, float("nan"), 1.0]) == [None, 2, None, 1]
    assert rank_values([]) == []


def test_mean_and_sample_std_against_hand_values():
    # 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sum of squares 32, sample variance 32 / 7
    mean, std = column_stats([2, 4, 4, 4, 5, 5, 7, 9, None])
    assert mean == pytest.approx(5.0)
    assert std == pytest.approx(math.sqrt(32 / 7))
    assert column_stats([3.0]) == (3.0, None)
    assert column_stats([None]) == (None, None)


def test_markdown_cells_are_value_and_rank_failed_is_a_dash():
    recs = [record("0", C=0.012, M1=714.4), record("1", C=0.009, M1=None, status="partial: M1 mechanism"),
            record("2", C=0.009, M1=639.0), failed("3")]
    rows = table_rows(table_markdown(recs, ["C", "M1"]))
    assert rows["design"] == ["C [-]", "M1 [t]"]
    assert rows["0"] == ["0.012 (3)", "714 (2)"]
    assert rows["1"] == ["0.009 (1)", "–"]
    assert rows["2"] == ["0.009 (1)", "639 (1)"]
    assert rows["3"] == ["–", "–"]


def test_markdown_mean_and_std_rows_by_hand():
    recs = [record(i, C=c, L=l, M1=m) for i, (c, l, m) in
            enumerate([(0.010, 1.0, 600.0), (0.020, 2.0, 800.0), (0.030, 6.0, 1000.0)])] + [failed(3)]
    rows = table_rows(table_markdown(recs, ["C", "L", "M1"]))
    # mean 0.02 / 3 / 800; sample std 0.01 / sqrt(7) = 2.65 / 200 (the failed design is left out)
    assert rows["mean"] == ["0.020", "3.00", "800"]
    assert rows["st. dev."] == ["0.010", "2.65", "200"]


def test_the_paper_table2_std_is_the_sample_std():
    rows = table_rows(table_markdown(paper_records(), METRICS))
    assert rows["mean"] == ["0.011", "0.154", "0.29", "758", "1570", "2449"]
    # the paper prints 0.004 0.053 0.07 95 191 194: the masses match ddof=1 (population: 92 185 188)
    assert rows["st. dev."][3:] == ["95", "191", "194"]
    assert rows["7"][3] == "610 (1)" and rows["14"][4] == "1284 (1)"  # the paper's winners


def test_markdown_with_reference_adds_the_paper_rows(tmp_path):
    path = write_table_md([record(0), record(1, M1=800.0)], tmp_path / "t.md", METRICS, "paper-table-2")
    rows = table_rows(path.read_text(encoding="utf-8"))
    assert rows["mean (paper)"][3:] == ["758", "1570", "2449"]
    assert rows["st. dev. (paper)"][3:] == ["95", "191", "194"]
    assert "dimensionless" in path.read_text(encoding="utf-8")


# ------------------------------------------------------------------------------------ CSV


def test_csv_keeps_a_failed_design_with_empty_cells_and_its_reason(tmp_path):
    recs = [record(0, C=0.012, M1=714.0), failed(1, "rule J refused: strip would collapse"),
            record(2, M3=None, status="partial: M3 mechanism: no thrust")]
    path = write_table_csv(recs, tmp_path / "table.csv", METRICS)
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    header = list(rows[0].keys())
    assert header[:10] == ["design", "family", *METRICS, "L_relative", "status"]
    assert header[10:12] == ["D_M1", "governing_M1"]
    assert {"D_M2", "governing_M3", "utilisation_M1", "buckling_factor_M3", "status_M2"} <= set(header)
    assert [r["design"] for r in rows] == ["0", "1", "2"]
    assert float(rows[0]["C"]) == 0.012 and float(rows[0]["M1"]) == 714.0
    assert rows[0]["governing_M1"] == "deflection" and float(rows[0]["D_M1"]) == 0.3
    bad = rows[1]
    assert bad["status"] == "failed: rule J refused: strip would collapse"
    assert all(bad[k] == "" for k in header if k not in ("design", "status"))
    assert all(r["family"] == "" for r in rows)  # plain designs
    assert rows[2]["M3"] == "" and rows[2]["M2"] != ""
    assert rows[2]["status_M3"].startswith("infeasible")
    assert not [p for p in tmp_path.iterdir() if p.name != "table.csv"]  # no temporary left behind


# ------------------------------------------------------------------------------- fidelity


def test_fidelity_spearman_is_one_for_scaled_paper_values():
    fid = fidelity(paper_records(scale=(2.0, 3.0, 40.0, 1.1, 0.9, 1.3)))
    for name in ("C", "S", "L", "L_relative", "M1", "M2", "M3"):
        assert fid["metrics"][name]["spearman"] == pytest.approx(1.0), name
        assert fid["metrics"][name]["pairs"] == 16


def test_fidelity_spearman_is_minus_one_when_the_order_is_reversed():
    data, labels, _ = paper_table2()
    # ours: 10,000 minus the paper's value, the best design of the paper is our worst
    recs = [record(lab, L_relative=10_000 - row[2], **{m: 10_000 - v for m, v in zip(METRICS, row)},
                   geometry=False) for lab, row in zip(labels, data)]
    fid = fidelity(recs)
    for name in ("C", "S", "L", "L_relative", "M1", "M2", "M3"):
        assert fid["metrics"][name]["spearman"] == pytest.approx(-1.0), name


def test_fidelity_ranges_means_and_matching_by_label():
    recs = [record("7", M1=600.0), record("3", M1=700.0), record("15", M1=950.0), record("99", M1=5.0),
            failed("0"), record("1", M1=None)]
    m1 = fidelity(recs)["metrics"]["M1"]
    assert m1["pairs"] == 3  # 99 is not in the paper; 0 and 1 have no value
    assert m1["spearman"] == pytest.approx(1.0)
    assert m1["ours_range"] == [5.0, 950.0] and m1["paper_range"] == [610.0, 968.0]
    assert m1["ours_mean"] == pytest.approx((600 + 700 + 950 + 5) / 4)
    assert m1["paper_mean"] == pytest.approx(758.1875)
    assert m1["paper_std"] == pytest.approx(np.std(paper_table2()[0][:, 3], ddof=1))
    assert m1["compared_with"] == "M1"


def test_fidelity_compares_paper_L_with_our_L_and_L_relative():
    fid = fidelity(paper_records())
    assert fid["metrics"]["L"]["compared_with"] == "L"
    assert fid["metrics"]["L_relative"]["compared_with"] == "L"
    assert fid["metrics"]["L_relative"]["ours_range"] == pytest.approx([0.15, 0.47])
    md = fidelity_markdown(fid)
    assert "| L_relative | L |" in md and "| L | L |" in md


def test_fidelity_with_too_few_pairs_has_no_correlation():
    m1 = fidelity([record("0", M1=1.0), record("1", M1=2.0)])["metrics"]["M1"]
    assert m1["spearman"] is None and m1["pairs"] == 2
    with pytest.raises(ValueError, match="unknown reference"):
        fidelity([], reference="nowhere")


# -------------------------------------------------------------------------------- figures


def test_gallery_is_a_valid_png_with_failed_and_partial_designs(tmp_path):
    recs = [record(0, sequence=""), failed(1, "relaxation diverged: $x$ <b>" + " long" * 40),
            record(2, status="partial: M3 mechanism", M3=None), DesignRecord("3", "", Status.OK)]
    recs[1].coarse = record(9).coarse  # a failed design with a coarse mesh still shows it
    path = draw_gallery(recs, tmp_path / "gallery.png", columns=3)
    assert is_png(path)
    assert [p.name for p in tmp_path.iterdir()] == ["gallery.png"]


def test_gallery_of_16_designs_with_8000_edge_patterns(tmp_path):
    recs = [record(i, pattern_n=64, sequence="-".join(f"G@({i},{k})" for k in range(i))) for i in range(16)]
    assert len(recs[0].pattern["edges"]) == 8064
    path = draw_gallery(recs, tmp_path / "gallery.png")
    assert is_png(path)


def test_som_png_of_complete_designs(tmp_path):
    recs = paper_records()[:6] + [failed(6)]
    path = draw_study_som(recs, tmp_path / "som.png", METRICS, seed=0, iterations=1000)
    assert is_png(path)
    assert [p.name for p in tmp_path.iterdir()] == ["som.png"]


def test_som_with_two_complete_designs_is_a_placeholder(tmp_path, monkeypatch):
    import matplotlib.image as mpimg

    import topofind.som

    def no_training(*args, **kwargs):
        raise AssertionError("train_som must not be called with fewer than 3 complete designs")

    monkeypatch.setattr(topofind.som, "train_som", no_training)
    recs = [record(0), record(1), record(2, M2=None), failed(3)]
    path = draw_study_som(recs, tmp_path / "som.png", METRICS)
    assert is_png(path)
    assert mpimg.imread(path).shape[:2] == (450, 900)  # the 6 x 3 in placeholder at 150 dpi


# ----------------------------------------------------------------------------------- HTML


def test_html_is_self_contained_and_escaped(tmp_path):
    recs = [record(0), record(1, M1=650.0), failed(2, "<script>alert('x')</script> & more"),
            record(3, status="partial: M2 <mechanism>", M2=None)]
    recs[0].files["frame M1"] = "designs/00/frame M1.json"
    draw_gallery(recs, tmp_path / "gallery.png")
    draw_study_som(recs, tmp_path / "som.png", METRICS)  # 2 complete designs: the placeholder
    page = write_report_html(tmp_path, recs, summary(reference="paper-table-2", name="a <b>study</b>"))
    text = page.read_text(encoding="utf-8")
    assert page.name == "report.html" and text.startswith("<!DOCTYPE html>")
    # nothing fetched from anywhere: no http(s) or protocol-relative src / href, no external CSS or JS
    refs = re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', text)
    assert refs and not [r for r in refs if r.startswith(("http", "//"))]
    assert "<link" not in text and "<script" not in text and "@import" not in text
    images = re.findall(r'<img [^>]*src="([^"]*)"', text)
    assert len(images) == 2 and all(s.startswith("data:image/png;base64,") for s in images)
    # escaped text
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; more" in text
    assert "a &lt;b&gt;study&lt;/b&gt;" in text and "partial: M2 &lt;mechanism&gt;" in text
    # relative, quoted links to the design files; settings, time and workers shown
    assert 'href="designs/00/coarse.json"' in text and 'href="designs/00/frame%20M1.json"' in text
    assert "density.target_length" in text and "1 min 24 s" in text and "2 worker(s)" in text
    assert "Fidelity to the reference" in text and "Spearman" in text


def test_html_without_reference_has_no_fidelity_table(tmp_path):
    text = write_report_html(tmp_path, [record(0), record(1)], summary(reference=None)).read_text(encoding="utf-8")
    assert "Fidelity" not in text
    assert "gallery.png was not written" in text  # missing images are said, not fatal


def test_write_report_writes_the_five_files(tmp_path):
    recs = [record(i, M1=700.0 + 10 * i, C=0.01 + 0.001 * (i % 3)) for i in range(4)] + [failed(4)]
    out = write_report(tmp_path / "study", recs, summary(reference="paper-table-2"), som_iterations=1000)
    assert list(out) == ["table.csv", "table.md", "gallery.png", "som.png", "report.html"]
    assert all(p.is_file() and p.parent == tmp_path / "study" for p in out.values())
    assert is_png(out["gallery.png"]) and is_png(out["som.png"])
    assert sorted(p.name for p in (tmp_path / "study").iterdir()) == sorted(out)  # no temporaries
    assert "failed: relaxation diverged" in out["report.html"].read_text(encoding="utf-8")


def test_values_within_1e_12_share_a_rank_and_numerical_zero_shows_as_zero():
    assert rank_values([1000.0, 1000.0 + 1e-10, 999.0]) == [2, 2, 1]
    assert rank_values([1e-17, -2e-17, 3e-17, 0.5]) == [1, 1, 1, 4]
    assert rank_values([0.010, 0.0100001]) == [1, 2]  # a real difference still ranks
    recs = [record(i, C=c) for i, c in enumerate([1e-17, -3e-17, 2e-17])]
    rows = table_rows(table_markdown(recs, ["C"]))
    assert [rows[str(i)] for i in range(3)] == [["0.000 (1)"]] * 3


def test_the_map_does_not_normalise_numerical_zero():
    from topofind.exploration.report import complete_designs

    recs = [record(i, C=c, M1=700.0 + i) for i, c in enumerate([1e-17, 3e-17, 2e-17, 0.0])]
    data, labels = complete_designs(recs, ["C", "M1"])
    assert labels == ["0", "1", "2", "3"]
    assert (data[:, 0] == 0.0).all() and data[:, 1].tolist() == [700.0, 701.0, 702.0, 703.0]


# ------------------------------------------------------------------------------- families


def family_records():
    """A plain design and the three members of a family ``j`` (one of them failed)."""
    recs = [record("base", sequence=""), record("j-0000", sequence="J@(0,4)", M1=650.0),
            failed("j-0001"), record("j-0002", sequence="J@(10,13)", M1=600.0)]
    for r in recs[1:]:
        r.family = "j"
    return recs


def test_a_family_member_says_its_family_in_every_table(tmp_path):
    recs = family_records()
    with open(write_table_csv(recs, tmp_path / "table.csv", METRICS), newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["design"], r["family"]) for r in rows] == [("base", ""), ("j-0000", "j"), ("j-0001", "j"),
                                                           ("j-0002", "j")]
    lines = table_markdown(recs, ["C", "M1"]).splitlines()
    assert lines[0] == "| design | family | C [-] | M1 [t] |"
    assert lines[2].startswith("| base |  | ") and lines[3].startswith("| j-0000 | j | 0.010 (1) | 650 (2) |")
    assert lines[6].startswith("| mean | | ")  # the statistics rows keep the columns in place
    assert all(line.count("|") == lines[0].count("|") for line in lines[:8])
    # a study without families has no family column in its Markdown
    assert table_markdown(recs[:1], ["C"]).splitlines()[0] == "| design | C [-] |"
    # the record keeps it through design.json
    assert DesignRecord.from_dict(recs[1].to_dict()).family == "j"


def test_the_html_report_lists_the_families_and_labels_their_members(tmp_path):
    recs = family_records()
    families = [{"name": "j", "sequence": "J", "enumerate": "all", "seed": None, "members": 3, "where": "s.toml:9"}]
    text = write_report_html(tmp_path, recs, summary(reference=None, families=families)).read_text(encoding="utf-8")
    assert "<h2>Families</h2>" in text
    row = re.search(r"<tr><td>j</td><td><code>J</code></td><td>([^<]*)</td><td>([^<]*)</td><td>(\d+)</td></tr>", text)
    assert row.groups() == ("every distinct result", "3: j-0000 … j-0002", "2")
    assert text.count('<td class="family">j</td>') == 3 and "<th>family</th>" in text
    sample = [dict(families[0], enumerate=5, seed=1)]
    text = write_report_html(tmp_path, recs, summary(reference=None, families=sample)).read_text(encoding="utf-8")
    assert "a sample of 5 (seed 1): the space gave 3" in text
    plain = write_report_html(tmp_path, recs[:1], summary(reference=None)).read_text(encoding="utf-8")
    assert "Families" not in plain and "<th>family</th>" not in plain
