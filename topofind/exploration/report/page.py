"""``report.html``: one self-contained page of a study, readable offline (its CSS is the
package's ``report.css``; the images are embedded)."""

from __future__ import annotations

import base64
import functools
import html
import json
import os
from importlib import resources
from pathlib import Path
from typing import Any, Sequence
from urllib.parse import quote

from topofind.formats.atomic import write_text_atomic

from ..fidelity import fidelity, fidelity_rows
from ..records import DesignRecord, Status
from .tables import higher_is_better_note, table_cells
from .values import MISSING, as_records, number
from .values import units as column_units

__all__ = ["write_report_html"]


@functools.lru_cache(maxsize=1)
def _css() -> str:
    return "\n" + resources.files(__package__).joinpath("report.css").read_text(encoding="utf-8")


# rank colours, best to worst: a light green - white - light red ramp (the text stays readable)
_RAMP = ((0.0, (166, 219, 160)), (0.5, (247, 247, 247)), (1.0, (244, 165, 130)))


def _rank_colour(rank: int, n: int) -> str:
    t = 0.0 if n <= 1 else (rank - 1) / (n - 1)
    for (t0, c0), (t1, c1) in zip(_RAMP, _RAMP[1:]):
        if t <= t1:
            f = (t - t0) / (t1 - t0)
            return "#" + "".join(f"{round(a + f * (b - a)):02x}" for a, b in zip(c0, c1))
    return "#" + "".join(f"{c:02x}" for c in _RAMP[-1][1])


def _status_class(status: Status) -> str:
    """` class="failed"` / ` class="partial"` for a table cell, nothing for OK."""
    return f' class="{status.value}"' if status in (Status.FAILED, Status.PARTIAL) else ""


def _e(text: Any) -> str:
    return html.escape(str(text), quote=True)


def _flatten(settings: Any, prefix: str = "") -> list[tuple[str, str]]:
    """Nested settings as (dotted key, value text) pairs."""
    if isinstance(settings, dict):
        out = []
        for k, v in settings.items():
            out += _flatten(v, f"{prefix}.{k}" if prefix else str(k))
        return out
    if isinstance(settings, (list, tuple)):
        text = json.dumps(settings, default=str)
    else:
        text = str(settings)
    return [(prefix or "(value)", text)]


def _duration(seconds: Any) -> str:
    s = number(seconds)
    if s is None:
        return MISSING
    if s < 60:
        return f"{s:.1f} s"
    m, sec = divmod(round(s), 60)
    h, m = divmod(m, 60)
    return (f"{h} h {m:02d} min {sec:02d} s" if h else f"{m} min {sec:02d} s") + f" ({s:.0f} s)"


def _html_table2(records: Sequence[DesignRecord], metrics: Sequence[str], units: dict, reference: str | None) -> str:
    t = table_cells(records, metrics, reference)
    u = column_units(metrics, units)
    families = any(r.family for r in records)  # a study with families: a column says whose member each is
    out = ['<table class="num"><thead><tr><th>design</th>' + ("<th>family</th>" if families else "")]
    out += [f"<th>{_e(m)} [{_e(u[m])}]</th>" if u[m] else f"<th>{_e(m)}</th>" for m in metrics]
    out.append("</tr></thead><tbody>")
    for i, (label, r) in enumerate(zip(t["labels"], records)):
        seq = r.sequence or "(start topology)"
        out.append(f'<tr><td title="{_e(seq)}"{_status_class(r.status)}>{_e(label)}</td>'
                   + (f'<td class="family">{_e(r.family)}</td>' if families else ""))
        for m in metrics:
            c = t["columns"][m]
            rank = c["rank"][i]
            if rank is None:
                out.append(f'<td class="missing">{_e(c["text"][i])}</td>')
            else:
                out.append(f'<td style="background:{_rank_colour(rank, c["n"])}">{_e(c["text"][i])} '
                           f'<span class="rank">({rank})</span></td>')
        out.append("</tr>")
    out.append("</tbody><tbody>")
    rows = [("mean", [t["columns"][m]["mean"] for m in metrics]),
            ("st. dev.", [t["columns"][m]["std"] for m in metrics])] + t["extra"]
    for name, cells in rows:
        out.append(f'<tr class="stat"><td>{_e(name)}</td>' + ("<td></td>" if families else "")
                   + "".join(f"<td>{_e(c)}</td>" for c in cells) + "</tr>")
    out.append("</tbody></table>")
    out.append('<p class="note">Rank 1 = lowest = best (green), the highest red; equal values share a rank; '
               "– = failed, not ranked. St. dev. = sample standard deviation (as the paper's Table 2). "
               f"Hover a design for its rule sequence.{_e(higher_is_better_note(metrics))}</p>")
    return "\n".join(out)


def _html_fidelity(records: Sequence[DesignRecord], reference: str) -> str:
    try:
        fid = fidelity(records, reference)
    except ValueError as exc:
        return f'<p class="failed">{_e(exc)}</p>'
    header, rows = fidelity_rows(fid)
    out = ['<table class="num"><thead><tr>' + "".join(f"<th>{_e(h)}</th>" for h in header) + "</tr></thead><tbody>"]
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>")
    out.append("</tbody></table>")
    notes = [f"{name}: {e['note']}" for name, e in fid["metrics"].items() if e.get("note")]
    out.append(f'<p class="note">Reference {_e(reference)}: {len(fid["matched"])} of {fid["designs"]} designs '
               "matched by label; Spearman rank correlation over the designs with a value on both sides "
               f"(1 = same order). {_e('; '.join(notes))}.</p>")
    return "\n".join(out)


def _html_image(folder: Path, name: str, alt: str) -> str:
    p = folder / name
    if not p.is_file():
        return f'<p class="note">{_e(name)} was not written.</p>'
    data = base64.b64encode(p.read_bytes()).decode("ascii")
    mime = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}.get(
        p.suffix.lower(), "application/octet-stream")
    return f'<img alt="{_e(alt)}" src="data:{mime};base64,{data}">'


def _href(rel: Any) -> str:
    """A relative link to a file of the output folder (URL-quoted, then HTML-escaped)."""
    text = str(rel).replace(os.sep, "/")
    return _e(quote(text, safe="/-_.~"))


def _html_failures(records: Sequence[DesignRecord]) -> str:
    items = []
    for r in records:
        bad = [(c, s.status_text) for c, s in r.conditions.items() if not s.ok]
        if r.status is Status.OK and not bad:
            continue
        cls = "failed" if r.status is Status.FAILED else "partial"
        sub = "".join(f"<li>{_e(c)}: {_e(s)}</li>" for c, s in bad)
        items.append(f'<li><b>design {_e(r.design)}</b> <code>{_e(r.sequence or "(start topology)")}</code>: '
                     f'<span class="{cls}">{_e(r.status_text)}</span>' + (f"<ul>{sub}</ul>" if sub else "") + "</li>")
    return "<ul>" + "\n".join(items) + "</ul>" if items else "<p>None: every design and condition succeeded.</p>"


def _html_families(families: Sequence[dict], records: Sequence[DesignRecord]) -> str:
    """One row per family of the study: its sequence, how it was expanded, and its members."""
    out = ['<table class="kv"><thead><tr><th>family</th><th>rule sequence</th><th>expanded</th>'
           "<th>members</th><th>ok</th></tr></thead><tbody>"]
    for f in families:
        members = [r for r in records if r.family == f.get("name")]
        n, asked = f.get("members", len(members)), f.get("enumerate")
        how = ("every distinct result" if asked == "all" else
               f"a sample of {asked} (seed {f.get('seed')})" + (f": the space gave {n}" if n != asked else ""))
        names = " … ".join(dict.fromkeys(r.design for r in (members[:1] + members[-1:])))  # first … last
        ok = sum(r.status is Status.OK for r in members)
        out.append(f"<tr><td>{_e(f.get('name'))}</td><td><code>{_e(f.get('sequence'))}</code></td><td>{_e(how)}</td>"
                   f"<td>{_e(n)}: {_e(names)}</td><td>{ok}</td></tr>")
    out.append("</tbody></table>")
    out.append('<p class="note">A family is a design whose rule sequence has steps without a site: each distinct '
               "result is a design of its own, named after the family, with the sequence (with sites) that made "
               "it.</p>")
    return "\n".join(out)


def _html_designs(records: Sequence[DesignRecord]) -> str:
    families = any(r.family for r in records)
    out = ['<table class="kv"><thead><tr><th>design</th>' + ("<th>family</th>" if families else "")
           + "<th>rule sequence</th><th>status</th><th>time</th><th>files</th></tr></thead><tbody>"]
    for r in records:
        links = " ".join(f'<a href="{_href(v)}">{_e(k)}</a>' for k, v in r.files.items() if v)
        seconds = sum(x for v in r.seconds.values() if (x := number(v)) is not None)
        out.append(f"<tr><td>{_e(r.design)}</td>" + (f"<td>{_e(r.family)}</td>" if families else "")
                   + f"<td><code>{_e(r.sequence or '(start topology)')}"
                   f"</code></td><td{_status_class(r.status)}>{_e(r.status_text)}</td><td>{_e(_duration(seconds))}</td>"
                   f"<td>{links}</td></tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _workers(value) -> str:
    """The executor as the runner describes it ("2 worker processes"), or a bare count."""
    return f"{value} worker(s)" if isinstance(value, int) else str(value)


def write_report_html(folder: str | os.PathLike, records: Sequence[DesignRecord], summary: dict,
                      images: Sequence[str] = ("gallery.png", "som.png")) -> Path:
    """Write ``report.html``: one self-contained page of the study, readable offline.

    The page holds the title, the study settings, the Table-2-shaped table (ranks coloured as a
    heat map; a family column when the study has families), the families
    (``summary["families"]``) with their members, the fidelity table when ``summary["reference"]``
    is set, the images of ``folder`` embedded as base64 data URIs, the failures with their
    reasons, per design relative links to its files, the total time and the number of workers.
    No external CSS, scripts or fonts; all text is HTML-escaped.

    Parameters
    ----------
    folder : path-like
        The study's output folder (the images are read from it; the page is written in it).
    records : sequence of DesignRecord
        The design records.
    summary : dict
        ``name``, ``metrics``, ``units``, ``reference``, ``settings``, ``seconds``, ``workers``;
        ``families`` (the accounts of `topofind.exploration.families.expand_study`), optional.
    images : sequence of str
        Image files of ``folder`` to embed (gallery, then map).

    Returns
    -------
    Path
    """
    folder = Path(folder)
    records = as_records(records)
    metrics = list(summary.get("metrics") or ["C", "S", "L", "M1", "M2", "M3"])
    name = str(summary.get("name") or "study")
    reference = summary.get("reference")
    n = len(records)
    failed = sum(r.status is Status.FAILED for r in records)
    partial = sum(r.status is Status.PARTIAL for r in records)
    ok = n - failed - partial
    captions = {"gallery.png": "Designs: coarse meshes and patterns (Figures 12–13)",
                "som.png": "Self-organising map (Figure 15)"}

    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>topofind study: {_e(name)}</title><style>{_css()}</style></head><body>",
        f"<h1>topofind study: {_e(name)}</h1>",
        f'<p class="meta">{n} designs: {ok} ok, {partial} partial, {failed} failed · total time '
        f"{_e(_duration(summary.get('seconds')))} · {_e(_workers(summary.get('workers', MISSING)))}</p>",
        '<p class="meta">Every design in 3-D, the sortable table, parallel coordinates and a scatter of any '
        'two metrics: <a href="report-interactive.html">report-interactive.html</a> (written by '
        "<code>topofind explore</code> beside this page).</p>",
        "<h2>Settings</h2>",
    ]
    settings = _flatten(summary.get("settings") or {})
    if settings:
        parts.append('<table class="kv"><tbody>' + "".join(
            f"<tr><td>{_e(k)}</td><td><code>{_e(v)}</code></td></tr>" for k, v in settings) + "</tbody></table>")
    else:
        parts.append('<p class="note">No settings recorded.</p>')
    parts += ["<h2>Performance of each design (Table 2)</h2>",
              _html_table2(records, metrics, summary.get("units") or {}, reference)]
    if summary.get("families"):
        parts += ["<h2>Families</h2>", _html_families(summary["families"], records)]
    if reference:
        parts += [f"<h2>Fidelity to the reference ({_e(reference)})</h2>", _html_fidelity(records, reference)]
    for img in images:
        caption = captions.get(img, img)
        parts += [f"<h2>{_e(caption)}</h2>", _html_image(folder, img, caption)]
    parts += ["<h2>Failures</h2>", _html_failures(records), "<h2>Designs and files</h2>", _html_designs(records),
              "</body></html>", ""]
    path = folder / "report.html"
    write_text_atomic(path, "\n".join(parts))
    return path


