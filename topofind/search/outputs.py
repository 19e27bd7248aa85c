"""What a search writes in DIR: front.csv, trials.csv, front.toml, report.html (the design
folders designs/NAME/ are `explore`'s, written as each batch runs).

* ``front.csv``: the non-dominated designs: name, sequence with sites, objectives, status,
  certificate;
* ``trials.csv``: every evaluation, in order, with its steps' fates and the normalised
  hypervolume after it;
* ``front.toml``: a study of the front's designs with the search's settings, which
  ``topofind explore front.toml`` (``--quick`` if the search was) evaluates to the same numbers;
* ``report.html``: the front against the study's own designs, hypervolume against evaluations,
  and the gallery of the front.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
from pathlib import Path

from topofind.formats.atomic import atomic_write

__all__ = ["write_outputs", "study_toml"]


def _csv(path: Path, header: list, rows: list) -> None:
    with atomic_write(path, "w") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def _fmt(v):
    return "" if v is None else (f"{v:.6g}" if isinstance(v, float) else v)


def _steps_text(steps) -> str:
    return "; ".join(f"{s['rule']}{' (orbit)' if s.get('scope') == 'orbit' else ''}: {s['status']}" for s in steps or [])


def _q(value) -> str:
    return json.dumps(value)  # a TOML basic string or array of numbers/strings


def study_toml(study, designs, note: str = "") -> str:
    """A study file with ``study``'s settings and ``designs`` (a list of (name, sequence))."""
    lines = [f"# {line}" for line in note.splitlines()] + ["", "[study]", f"name = {_q(study.name + '-front')}"]
    for key in ("example", "domain", "surface", "start"):
        if getattr(study, key):
            lines.append(f"{key} = {_q(getattr(study, key))}")
    lines.append(f"renumber = {_q(study.renumber)}")
    if study.spacing is not None:
        lines.append(f"spacing = {study.spacing!r}")
    if study.rules_dirs:
        lines.append(f"rules_dirs = {_q(list(study.rules_dirs))}")
    if study.reference:
        lines.append(f"reference = {_q(study.reference)}")
    lines += ["", "[densify]"]
    lines.append(f"density = {study.density}" if study.density else f"target_length = {study.target_length!r}")
    lines.append(f"quick_target_length = {study.quick_target_length!r}")
    lines += ["", "[pattern]", f"operator = {_q(study.pattern)}", "", "[relax]",
              f"iterations = {study.relax_iterations}", f"damping = {study.damping!r}", "", "[metrics]",
              f"planarity = {_q(study.planarity)}", f"fabrication = {_q(list(study.fabrication))}", "", "[structure]",
              f"thickness = {study.thickness!r}", f"deflection_limit = {study.deflection_limit!r}",
              f"utilisation = {_q(study.utilisation)}", f"D_max = {study.D_max!r}", "", "[structure.conditions]"]
    lines += [f"{c} = {_q(w)}" for c, w in study.conditions.items()]
    for name, sequence in designs:
        lines += ["", "[[design]]", f"name = {_q(name)}", f"sequence = {_q(sequence)}"]
    return "\n".join(lines) + "\n"


def write_outputs(plan, folder: Path, outcome) -> dict:
    objectives = list(plan.config.objectives)
    trials, front = outcome.trials, outcome.front_trials
    files = {}
    _csv(folder / "front.csv", ["design", "origin", "sequence", *objectives, "status", "certificate"],
         [[t["name"], t["origin"], t["sequence"], *map(_fmt, t["values"]), t["status"], t["certificate"]] for t in front])
    files["front.csv"] = folder / "front.csv"
    metric_cols = ["C", "S", "L", "L_relative", *plan.study.conditions, "faces", "poles", "singularities"]
    rows = []
    for t, hv in zip(trials, outcome.history):
        m = t.get("metrics") or {}
        rows.append([t["order"] + 1, t["name"], t["origin"], t["sequence"], *(_fmt(m.get(c)) for c in metric_cols),
                     t["status"], t.get("duplicate_of") or "", t["certificate"], _steps_text(t.get("steps")),
                     _fmt(float(hv))])
    _csv(folder / "trials.csv", ["evaluation", "design", "origin", "sequence", *metric_cols, "status", "duplicate_of",
                                 "certificate", "steps", "hypervolume"], rows)
    files["trials.csv"] = folder / "trials.csv"
    note = (f"The front of `topofind search` on {plan.study.name} ({', '.join(objectives)}; {plan.sampler}, seed "
            f"{plan.seed}, {len(trials)} evaluations).\nRe-evaluate: topofind explore front.toml"
            f"{' --quick' if plan.quick else ''} -o DIR")
    with atomic_write(folder / "front.toml", "w") as fh:
        fh.write(study_toml(plan.study, [(t["name"], t["sequence"]) for t in front], note))
    files["front.toml"] = folder / "front.toml"
    with atomic_write(folder / "report.html", "w") as fh:
        fh.write(_report(plan, folder, outcome))
    files["report.html"] = folder / "report.html"
    return files


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def _plots(plan, outcome) -> tuple[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    obj = list(plan.config.objectives)
    pairs = [(0, j) for j in range(1, len(obj))] or [(0, 0)]
    fig, axes = plt.subplots(1, len(pairs), figsize=(5.5 * len(pairs), 4.2), squeeze=False)
    ok = [t for t in outcome.trials if t["values"] is not None and t["status"] == "ok"]
    front = outcome.front_trials
    for ax, (a, b) in zip(axes[0], pairs):
        ax.scatter([t["values"][a] for t in ok], [t["values"][b] for t in ok], s=10, c="0.75", label="evaluated")
        seeds = [t for t in ok if t["origin"] == "study"]
        ax.scatter([t["values"][a] for t in seeds], [t["values"][b] for t in seeds], s=36, marker="s",
                   facecolors="none", edgecolors="tab:blue", label="the study's designs")
        for t in seeds:
            ax.annotate(t["name"].removeprefix("study-"), (t["values"][a], t["values"][b]), fontsize=7, color="tab:blue")
        fr = sorted(front, key=lambda t: t["values"][a])
        ax.plot([t["values"][a] for t in fr], [t["values"][b] for t in fr], "o-", c="tab:red", ms=5, label="front")
        ax.set_xlabel(obj[a])
        ax.set_ylabel(obj[b])
        ax.legend(fontsize=7)
    scatter = _png(fig)
    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    ax.plot(range(1, len(outcome.history) + 1), outcome.history, c="tab:red")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("hypervolume (normalised)")
    return scatter, _png(fig)


def _gallery(folder: Path, front) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    shown = [t for t in front if (folder / "designs" / t["name"] / "pattern.json").is_file()][:24]
    if not shown:
        return ""
    cols = min(4, len(shown))
    rows = -(-len(shown) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.8 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, t in zip(axes.flat, shown):
        p = json.loads((folder / "designs" / t["name"] / "pattern.json").read_text())
        X = np.asarray(p["vertices"], float)
        for f in p["faces"]:
            P = X[list(f) + [f[0]], :2]
            ax.plot(P[:, 0], P[:, 1], lw=0.4, c="0.3")
        ax.set_aspect("equal")
        ax.set_title(t["name"], fontsize=8)
    return _png(fig)


def _report(plan, folder: Path, outcome) -> str:
    obj = list(plan.config.objectives)
    scatter, curve = _plots(plan, outcome)
    gallery = _gallery(folder, outcome.front_trials)
    e = html.escape
    rows = "".join(
        f"<tr><td>{e(t['name'])}</td><td>{e(t['origin'])}</td><td><code>{e(t['sequence'] or '(none)')}</code></td>"
        + "".join(f"<td>{v:.4g}</td>" for v in t["values"]) + "</tr>" for t in outcome.front_trials)
    hv = outcome.history[-1] if outcome.history else 0.0
    seeds = [t for t in outcome.trials if t["origin"] == "study" and t["values"] is not None]
    from .pareto import hypervolume, normaliser

    base_hv = hypervolume(normaliser(outcome.baseline)[0](outcome.baseline), normaliser(outcome.baseline)[1]) \
        if outcome.baseline else 0.0
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>search: {e(plan.study.name)}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}td,th{{padding:2px 8px;text-align:left}}</style></head><body>
<h1>Search of {e(plan.study.name)}: {e(', '.join(obj))}</h1>
<p>{len(outcome.trials)} evaluations ({plan.sampler}, seed {plan.seed}{', quick density' if plan.quick else ''});
{len(outcome.front)} designs on the front. Hypervolume (normalised by the {len(seeds) or len(outcome.baseline)}
{'study designs' if seeds else 'evaluated designs'}' ranges, reference 1.1 x their worst): {hv:.4f}
against {base_hv:.4f} for {'the study designs' if seeds else 'the baseline'} ({hv / base_hv if base_hv else float('nan'):.2f} x).</p>
<h2>The front against the study's designs</h2><img src="data:image/png;base64,{scatter}">
<h2>Hypervolume against evaluations</h2><img src="data:image/png;base64,{curve}">
<h2>The front</h2><table><tr><th>design</th><th>origin</th><th>sequence</th>{''.join(f'<th>{e(o)}</th>' for o in obj)}</tr>{rows}</table>
{f'<h2>Gallery of the front</h2><img src="data:image/png;base64,{gallery}">' if gallery else ''}
</body></html>
"""
