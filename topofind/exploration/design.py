"""One design through the pipeline, each stage's file and picture written (``topofind design``).

domain (or example, or a coarse mesh) -> coarse mesh (medial axis) -> rule sequence -> dense mesh
-> relaxed on the surface -> patterns (each relaxed again) -> thrust network. The geometry stages
are those of a study's designs (`topofind.exploration.pipeline.design_geometry`, the source from
`topofind.exploration.source.resolve_source`): the edited coarse mesh's boundary is refitted on
the design boundary before it is densified, as in `topofind explore`. Everything is first written
to a temporary folder beside the target, which replaces the target's files only when every stage
has succeeded: a failed design leaves nothing half-written.

Files: ``coarse.json`` (+ ``coarse.png``, the decomposition), ``coarse-edited.json`` (with a
sequence: the edited mesh on the design), ``dense.json``/``.png``, ``dense-relaxed.json``/``.png``,
``pattern-OP.json``/``.png`` and ``pattern-OP-relaxed.json``/``.png`` per operator,
``thrust.json``/``.png`` (with ``formfind``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from topofind.errors import InputError
from topofind.formats.readers import loads_toml

from .pipeline import design_geometry, rule_library
from .source import resolve_source, start_topology

__all__ = ["DESIGN_KEYS", "load_design_config", "write_design"]

DESIGN_KEYS = {
    "name": str, "example": str, "domain": str, "surface": str, "coarse": str, "spacing": (int, float),
    "sequence": str, "target_length": (int, float), "patterns": list, "relax_iterations": int,
    "formfind": bool,
}


def load_design_config(path: Path) -> dict:
    """The ``[design]`` table of a TOML file, with its keys and types checked (paths resolved)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    data = loads_toml(text, str(path))
    extra = set(data) - {"design"}
    if extra or "design" not in data:
        raise InputError(f"{path}: expected one [design] table, found {sorted(data) or 'nothing'}")
    design = data["design"]
    for key, value in design.items():
        if key not in DESIGN_KEYS:
            raise InputError(f"{path}: [design] has an unknown key '{key}' (known: {', '.join(DESIGN_KEYS)})")
        kind = DESIGN_KEYS[key]
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            raise InputError(f"{path}: [design] {key} = {value!r} has the wrong type")
    sources = [k for k in ("example", "domain", "coarse") if k in design]
    if len(sources) != 1:
        raise InputError(f"{path}: [design] needs exactly one of example, domain or coarse (found {sources or 'none'})")
    if design.get("target_length", 1) <= 0:
        raise InputError(f"{path}: [design] target_length must be positive")
    for key in ("domain", "surface", "coarse"):
        if key in design:
            design[key] = str((path.parent / design[key]).resolve())
    return design


def _relaxed_file(data: dict, result, stem: Path) -> dict:
    """``stem.json`` (the input's keys, the relaxed vertices, the relaxation report) and ``stem.png``."""
    from topofind.formats.polygons import polymesh_from_dict, write_polygon_json
    from topofind.relaxation.draw import draw_relaxation

    mesh = polymesh_from_dict(data, str(stem))
    out = mesh.to_dict(result.vertices)
    out["relaxation"] = dict(result.summary(), method="area", fixed_vertices=result.fixed.tolist())
    draw_relaxation(mesh, result, stem.with_suffix(".png"))
    write_polygon_json(out, stem.with_suffix(".json"))
    return out


def _thrust_network(data: dict, stem: Path) -> None:
    """The thrust network of the relaxed dense mesh (TNA, 1 kN/m², on its fixed vertices, else
    its boundary), fitted to its surface: ``stem.json`` and ``stem.png``."""
    from topofind.formats.polygons import index_list, polymesh_from_dict, write_polygon_json
    from topofind.formfinding import thrust_network
    from topofind.formfinding.draw import draw_network

    mesh = polymesh_from_dict(data, str(stem))
    supports = np.unique(np.concatenate([index_list(mesh, k) for k in ("supports", "fixed")]))
    smask = np.zeros(mesh.n_vertices, bool)
    smask[supports] = True
    if not smask.any():
        smask = mesh.boundary_mask()
    z = mesh.vertices[:, 2]
    fit, target = None, None
    if (~smask).any() and np.ptp(z[~smask]) > 1e-12:
        fit = True
    else:
        target = float(z[smask].max()) + 0.2 * float(np.ptp(mesh.vertices[:, :2], axis=0).min())
    res = thrust_network(mesh, supports=smask, load=1.0, target_height=target, fit_surface=fit, iterations=10)
    out = mesh.to_dict(res.vertices)
    out["formfinding"] = dict(res.summary(), method="tna", load=1.0, target_height=target,
                              supports=np.flatnonzero(smask).tolist(), edges=mesh.edges.tolist(),
                              q=np.asarray(res.q).tolist(), forces=np.asarray(res.forces).tolist())
    draw_network(res.vertices, mesh.edges, res.forces, stem.with_suffix(".png"), supports=smask)
    write_polygon_json(out, stem.with_suffix(".json"))


def _stages(design: dict, work: Path) -> None:
    from topofind.dense.draw import draw_dense
    from topofind.formats import read_mesh, write_mesh
    from topofind.formats.dense import dense_to_dict, write_dense
    from topofind.formats.patterns import pattern_to_dict, write_pattern
    from topofind.patterns.draw import draw_pattern

    source = resolve_source(design.get("example"), design.get("domain"), design.get("surface"))
    if "coarse" in design:
        shutil.copyfile(design["coarse"], work / "coarse.json")
        mesh = read_mesh(design["coarse"])
    else:
        from topofind.geometry.draw import draw_decomposition

        mesh, dec, _ = start_topology(source, spacing=design.get("spacing"))
        write_mesh(mesh, work / "coarse.json")
        draw_decomposition(dec, work / "coarse.png")
    sequence = design.get("sequence", "")
    stages = design_geometry(mesh, source, sequence=sequence, library=rule_library() if sequence else None,
                             target_length=design.get("target_length", 1.6),
                             patterns=[str(op) for op in design.get("patterns", [])],
                             relax_iterations=design.get("relax_iterations", 20))
    if sequence:
        write_mesh(stages.coarse, work / "coarse-edited.json")
    write_dense(stages.dense, work / "dense.json")
    draw_dense(stages.dense, work / "dense.png")
    relaxed = _relaxed_file(dense_to_dict(stages.dense), stages.relaxed, work / "dense-relaxed")
    for op, (pattern, result) in stages.patterns.items():
        write_pattern(pattern, work / f"pattern-{op}.json")
        draw_pattern(pattern, work / f"pattern-{op}.png")
        _relaxed_file(pattern_to_dict(pattern), result, work / f"pattern-{op}-relaxed")
    if design.get("formfind", True):
        _thrust_network(relaxed, work / "thrust")


def write_design(design: dict, target) -> list[str]:
    """Run ``design`` (a checked `load_design_config` table) and write its files into ``target``,
    all or nothing; the names of the files written."""
    from topofind.patterns import OPERATORS

    for op in design.get("patterns", []):
        if not isinstance(op, str) or any(s.strip() not in OPERATORS for s in op.split(",")):
            raise InputError(f"[design] patterns: unknown operator {op!r} (known: {', '.join(OPERATORS)})")
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise InputError(f"-o {target}: exists and is not a folder")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    except OSError as exc:
        raise InputError(f"-o {target}: cannot write: {exc.strerror or exc}") from None
    try:
        _stages(design, work)
        target.mkdir(parents=True, exist_ok=True)
        names = sorted(p.name for p in work.iterdir())
        for name in names:
            os.replace(work / name, target / name)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return names
