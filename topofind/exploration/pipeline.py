"""One design of a study, stage by stage: pure functions from plain data to plain data.

Two kinds of task, so that any `concurrent.futures.Executor` (a process pool, a Dask cluster) can
run them and the progress shows every stage:

* `run_geometry` — rules on the start topology -> dense quad mesh (one density per strip) ->
  relaxed on the surface -> pattern (the quad mesh itself, or a Conway operator, relaxed again)
  -> fabrication metrics;
* `run_sizing` — one support condition of one design: its thrust points, the paper's seven load cases, the smallest
  CHS diameter meeting deflection, utilisation and buckling, the mass, and the frame model file.

Tasks and results are dicts of JSON-able values and numpy arrays (they travel by pickle), built
from a `topofind.exploration.study.Study`; nothing here knows of files, caches or the CLI.

Examples
--------
>>> from topofind.engine.examples import grid
>>> from topofind.formats.topofind_json import mesh_to_dict
>>> task = geometry_task_for_tests(mesh_to_dict(grid(2, 2, size=8.0)))
>>> geo = run_geometry(task)
>>> geo["counts"]["dense_faces"], round(geo["metrics"]["C"], 6)
(64, 0.0)
>>> out = run_sizing(sizing_task(geo, "M1", task))
>>> out["status"], out["governing"] in ("deflection", "utilisation", "buckling", "minimum diameter")
('ok', True)
"""

from __future__ import annotations

import functools
import math
import time

import numpy as np

from topofind.errors import InputError, RuleRefused, TopofindError
from topofind.geometry.domain import signed_area

__all__ = ["geometry_stage", "sizing_stage", "run_geometry", "run_sizing", "sizing_task", "thrust_locations", "thrust_point_indices", "geometry_task_for_tests"]

#: turning angle [degrees] above which an outer-boundary vertex is a corner (for "corners" thrust)
CORNER_ANGLE = 30.0


# ------------------------------------------------------------------------------------ geometry


@functools.lru_cache(maxsize=8)
def _cached_library(rules_dirs: tuple, digest: str):
    from topofind.engine.library import builtin_library, load_rules

    return load_rules(rules_dirs) if rules_dirs else builtin_library()


def rule_library(rules_dirs=(), digest: str = ""):
    """The compiled rules (built-in, plus ``rules_dirs``), loaded once per process and per
    ``digest`` of the rule files (a long-lived worker sees edited rules as new ones)."""
    from topofind.grammar import DslError

    try:
        return _cached_library(tuple(rules_dirs), digest)
    except DslError as exc:
        raise InputError(str(exc)) from None
    except OSError as exc:
        raise InputError(f"cannot read rules: {exc}") from None


def surface_and_curves(source: dict):
    """The surface and the boundary curves the relaxation slides on (plan (x, y) on a height field,
    (x, y, 0) without a surface; none on a NURBS surface, whose domain is in (u, v))."""
    if source.get("example") == "british-museum":
        from topofind.examples.british_museum import british_museum_domain, british_museum_surface

        return british_museum_surface(), british_museum_domain().boundary_curves()
    surface = curves = None
    if source.get("surface"):
        from topofind.geometry.surfaces import load_surface

        surface = load_surface(source["surface"])
    if source.get("domain") and getattr(surface, "kind", None) != "nurbs":
        from topofind.geometry.domain import load_domain

        curves = load_domain(source["domain"]).boundary_curves()
        if surface is None:  # relaxed in 3-D: the curves too
            curves = [np.column_stack([np.asarray(c)[:, :2], np.zeros(len(c))]) for c in curves]
    return surface, curves


def _edges(faces) -> np.ndarray:
    """Unique undirected edges ``(m, 2)`` of faces given as index lists."""
    from topofind.metrics.fabrication import group_faces

    pairs = [np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2) for _, F in group_faces(faces).groups.values()]
    return np.unique(np.sort(np.vstack(pairs), axis=1), axis=0)


def _boundary_loops(vertices, faces) -> list[np.ndarray]:
    from topofind.relaxation.mesh import PolyMesh, pad_faces

    return PolyMesh(np.asarray(vertices, float), pad_faces(faces, len(vertices))).boundary_loops()


def thrust_locations(outline: np.ndarray, where: str) -> np.ndarray:
    """Plan points of a named thrust condition on a closed outline polygon ``(k, 2)``.

    ``"corners"``: the vertices where the outline turns by more than `CORNER_ANGLE`;
    ``"corners+midpoints"``: with the point half-way (by length) between consecutive corners.

    >>> square = np.array([[0, 0], [4, 0], [4, 2], [0, 2]], float)
    >>> thrust_locations(square, "corners+midpoints").tolist()
    [[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0], [2.0, 0.0], [4.0, 1.0], [2.0, 2.0], [0.0, 1.0]]
    """
    from topofind.relaxation.constraints import detect_corners

    P = np.asarray(outline, float)[:, :2]
    corners = detect_corners(P, [np.arange(len(P))], CORNER_ANGLE).tolist()
    if not corners:
        raise InputError(f"the outer boundary has no corner turning by more than {CORNER_ANGLE}°: "
                         "give the thrust points as plan locations [[x, y], ...]")
    out = [P[i] for i in corners]
    if where == "corners+midpoints":
        closed = np.vstack([P, P[:1]])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
        perimeter = s[-1]
        for a, b in zip(corners, corners[1:] + [corners[0]]):
            half = s[a] + ((s[b] - s[a]) % perimeter or perimeter) / 2
            t = half % perimeter
            out.append(np.array([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])]))
    return np.array(out, float)


def thrust_point_indices(vertices: np.ndarray, loops: list[np.ndarray], where, outline=None) -> np.ndarray:
    """Pattern vertices taking the horizontal thrust for a support condition.

    Parameters
    ----------
    vertices : (n, 3) array
    loops : boundary loops of the pattern (ordered vertex index arrays)
    where : "boundary" | "corners" | "corners+midpoints" | list of [x, y]
        ``"boundary"``: every boundary vertex (the paper's M1). A list gives plan locations, each
        taking its nearest boundary vertex. The named ones are located on ``outline`` by
        `thrust_locations` (the British Museum's M3 and M2), each taking its nearest vertex of the
        pattern's outer boundary.
    outline : (k, 2) array, optional
        The design's outer boundary (the domain's outer loop); default: the pattern's own.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [2, 2, 0], [1, 2, 0], [0, 2, 0], [0, 1, 0]], float)
    >>> loop = [np.arange(8)]
    >>> thrust_point_indices(sq, loop, "corners").tolist()
    [0, 2, 4, 6]
    >>> thrust_point_indices(sq, loop, "corners+midpoints").tolist()
    [0, 1, 2, 3, 4, 5, 6, 7]
    >>> thrust_point_indices(sq, loop, [[1.9, 1.2]]).tolist()
    [3]
    """
    X = np.asarray(vertices, float)
    if not loops:
        raise InputError("the pattern has no boundary to support")
    if isinstance(where, str) and where == "boundary":
        return np.unique(np.concatenate(loops)).astype(np.int64)
    if isinstance(where, str):
        outer = max(loops, key=lambda lp: abs(signed_area(X[lp])))
        locations = thrust_locations(X[outer, :2] if outline is None else outline, where)
        candidates = np.asarray(outer)
    else:
        locations = np.asarray(where, float).reshape(-1, 2)
        candidates = np.unique(np.concatenate(loops))
    d = np.linalg.norm(X[candidates, None, :2] - locations[None], axis=2)
    return np.unique(candidates[d.argmin(axis=0)]).astype(np.int64)


def _relax(vertices, faces, surface, curves, fixed, iterations: int, damping: float, fold_guard: bool = True):
    from topofind.relaxation.smoothing import relax

    return relax(np.asarray(vertices, float), faces, surface, fixed=fixed, curves=curves,
                 iterations=iterations, damping=damping, fold_guard=fold_guard).vertices


def run_geometry(task: dict) -> dict:
    """Rules, dense mesh, relaxation, pattern and fabrication metrics of one design.

    ``task`` keys: ``start`` (topofind mesh JSON dict), ``sequence``, ``rules_dirs``, ``source``
    (``example`` or ``domain``/``surface`` paths), ``target_length`` (or ``density``: one
    subdivision count for every strip), ``pattern`` (``"quad"`` or an
    operator), ``relax_iterations``, ``damping``, ``planarity``.

    Returns a dict with ``coarse`` (the edited coarse mesh JSON), ``vertices``, ``faces`` (the
    relaxed pattern), ``quads``/``triangles`` (the dense mesh), ``metrics``, ``per_face``,
    ``boundary`` (vertex indices), ``loops`` (boundary loops) and ``outline`` (the design's outer
    boundary in plan, for the thrust points), ``counts``, ``drawing``, ``seconds``.

    Raises
    ------
    RuleRefused
        The sequence does not apply to the start topology.
    InputError
        A stage refuses its input (bad density, diverging relaxation, ...).
    """
    from topofind.dense.densify import densify
    from topofind.engine.runner import Runner
    from topofind.engine.topology import is_singular
    from topofind.engine.validity import problems
    from topofind.formats.topofind_json import mesh_from_dict, mesh_to_dict
    from topofind.metrics.fabrication import face_planarity, face_skewness, fabrication_metrics

    t0 = time.perf_counter()
    mesh = mesh_from_dict(task["start"], "start topology")
    if task.get("sequence"):
        report = Runner(rule_library(task.get("rules_dirs") or (), task.get("rules_digest", ""))).run(mesh, task["sequence"])
        if report.stop_reason != "completed":
            raise RuleRefused(f"sequence {task['sequence']!r}: {report.message}", kind="no_match")
    bad = problems(mesh)
    if bad:
        raise InputError(f"the coarse mesh is not a valid quad mesh: {bad[0]}")
    surface, curves = surface_and_curves(task["source"])
    if curves:  # the edited boundary back on the design boundary
        from topofind.geometry.remap import fit_boundary

        mesh = fit_boundary(mesh, curves)
    embedding = None
    if task.get("embedding", "tutte") == "tutte":  # "rules": the paper-era rule-made positions
        from topofind.geometry.embedding import embed

        mesh, embedding = embed(mesh)
    if surface is not None:
        from topofind.geometry.surfaces import apply_surface

        apply_surface(mesh, surface)
    if task.get("density"):  # one subdivision count for every strip
        dense = densify(mesh, density=int(task["density"]), curved=True, curves=_exact(curves))
    else:
        dense = densify(mesh, float(task["target_length"]), curved=True, curves=_exact(curves))
    guard = task.get("fold_guard", True)
    if embedding is not None:  # a Coons patch may still fold next to a curved boundary: untangle it
        from topofind.geometry.embedding import untangle

        dense.vertices[:, :2], embedding.dense_folds, _ = untangle(dense.vertices, dense.faces, dense.boundary | dense.fixed)
    X = _relax(dense.vertices, dense.faces, surface, curves, np.flatnonzero(dense.fixed),
               task["relax_iterations"], task["damping"], guard)
    op = task.get("pattern", "quad")
    if op == "quad":
        faces = dense.faces
        vertex_singular = dense.vertex_singular()
    else:
        from topofind.patterns import apply_operator
        from topofind.patterns.pattern import as_pattern

        base = as_pattern(dense)
        base.vertices = X
        pattern = apply_operator(op, base)
        faces = pattern.faces.tolist()
        vertex_singular = pattern.vertex_singular
        X = _relax(pattern.vertices, faces, surface, curves, None, task["relax_iterations"], task["damping"], guard)
    fm = fabrication_metrics(X, faces, planarity=task.get("planarity", "segments"))
    loops = _boundary_loops(X, faces)
    outline = np.asarray(max(curves, key=lambda c: abs(signed_area(np.asarray(c)))))[:, :2] if curves else _coarse_outline(mesh)
    edges = _edges(faces)
    coarse = mesh_to_dict(mesh)
    ckeys = sorted(mesh.vertex)
    cindex = {k: i for i, k in enumerate(ckeys)}
    drawing = {
        "coarse": {
            "vertices": [list(_world(mesh, k)) for k in ckeys],
            "edges": [[cindex[u], cindex[v]] for u, v in mesh.edges()],
            "singular": [cindex[k] for k in ckeys if is_singular(mesh, k)],
            "poles": [cindex[k] for k in sorted(mesh.poles())],
        },
        "pattern": {
            "vertices": X.tolist(), "edges": edges.tolist(),
            "singular": np.flatnonzero(vertex_singular).tolist(),
        },
    }
    counts = {
        "inverted_faces": _inverted_faces(X, faces),
        "coarse_vertices": mesh.number_of_vertices(), "coarse_faces": mesh.number_of_faces(),
        "dense_vertices": int(len(X)), "dense_faces": int(len(faces)), "beams": int(len(edges)),
        "poles": len(mesh.poles()), "singularities": len(drawing["coarse"]["singular"]),
    }
    counts.update(_quality(X, faces, curves, surface, embedding))
    return {
        "coarse": coarse, "vertices": X, "faces": faces, "edges": edges,
        "metrics": {k: float(getattr(fm, k)) for k in ("C", "S", "L", "L_relative")},
        "per_face": {"C": face_planarity(X, faces, planarity=task.get("planarity", "segments")).tolist(),
                     "S": face_skewness(X, faces).tolist()},
        "loops": loops, "outline": np.asarray(outline, float)[:, :2],
        "boundary": np.unique(np.concatenate(loops)), "counts": counts, "drawing": drawing,
        "seconds": time.perf_counter() - t0,
    }


def _exact(curves):
    """The true boundary curves, when the domain gives some (else None: densify follows the polylines)."""
    return curves if curves and any(getattr(c, "exact", False) for c in curves) else None


def _quality(X, faces, curves, surface, embedding) -> dict:
    """The design's quality figures (`topofind.geometry.quality.plan_quality`) and what the
    embedding of its coarse mesh had to repair."""
    from topofind.geometry.quality import plan_quality

    height = surface if getattr(surface, "kind", None) == "height" else None
    q = plan_quality(X, faces, curves=[c for c in curves if np.asarray(c).shape[1] == 2] if curves else None,
                     surface=height)
    if embedding is not None:
        q["coarse_folds"], q["coarse_folds_repaired"] = embedding.folded, embedding.folded_before_repair - embedding.folded
        q["dense_folds_repaired"] = getattr(embedding, "dense_folds", 0)
    return q


def _inverted_faces(X: np.ndarray, faces) -> int:
    """Faces whose plan orientation is reversed (folded by the layout or the relaxation)."""
    count = 0
    from topofind.metrics.fabrication import group_faces

    for _, F in group_faces(faces).groups.values():  # one shoelace per face size, vectorised over the faces
        x, y = X[F, 0], X[F, 1]
        area = 0.5 * (x * np.roll(y, -1, axis=1) - y * np.roll(x, -1, axis=1)).sum(axis=1)
        count += int((area <= 0).sum())
    return count


def _world(mesh, k) -> tuple:
    """A coarse vertex where the pattern is: on the surface when it has been mapped (a NURBS
    mesh's ``xyz`` is its (u, v) parameter point), else its own position."""
    return tuple(mesh.vertex[k].get("surface_xyz") or mesh.xyz(k))


def _coarse_outline(mesh) -> np.ndarray:
    """The coarse mesh's outer boundary polygon in plan (its corners are the design's corners)."""
    from topofind.engine.topology import boundary_loops

    polygons = [np.array([_world(mesh, k)[:2] for k in cycle], float) for cycle in boundary_loops(mesh)]
    return max(polygons, key=lambda P: abs(signed_area(P)))


# -------------------------------------------------------------------------------------- sizing


def sizing_task(geometry: dict, condition: str, study_task: dict) -> dict:
    """The sizing task of one support condition of a design whose geometry is done."""
    s = study_task["structure"]
    return {
        "condition": condition, "where": study_task["conditions"][condition],
        "nodes": geometry["vertices"], "elements": geometry["edges"], "faces": geometry["faces"],
        "boundary": geometry["boundary"], "loops": geometry["loops"], "outline": geometry["outline"], **s,
    }


def run_sizing(task: dict) -> dict:
    """Size the tube diameter of one design under one support condition.

    ``task`` keys: ``nodes``, ``elements``, ``faces``, ``boundary`` (vertex indices, held
    vertically), ``where`` (the horizontal thrust: see `thrust_point_indices`), ``loops`` and
    ``outline`` (to find the thrust points), ``thickness``, ``deflection_limit``, ``utilisation``,
    ``D_max``.

    Returns a dict: ``status`` (``"ok"``, ``"infeasible: ..."``, ``"mechanism: ..."``), ``mass``
    [t] (None unless ok), ``D`` [m], ``governing``, the constraint values at ``D``, the number of
    analyses, ``model`` (the frame model JSON dict at ``D`` under ULS0 =
    1.35 (G + G') + 1.5 S0, self-weight lumped at the nodes) and ``seconds``.
    """
    from topofind.analysis.frame import MechanismError
    from topofind.analysis.sizing import DesignProblem, Limits, size_diameter, support_conditions

    t0 = time.perf_counter()
    n = len(task["nodes"])
    boundary = np.zeros(n, bool)
    boundary[np.asarray(task["boundary"], np.int64)] = True
    where = task["where"]
    thrust = None if isinstance(where, str) and where == "boundary" else \
        thrust_point_indices(task["nodes"], task["loops"], where, task.get("outline"))
    supports = support_conditions(boundary, thrust)
    base = {"condition": task["condition"], "mass": None, "D": None, "governing": None, "deflection": None,
            "utilisation": None, "buckling_factor": None, "evaluations": 0, "model": None,
            "thrust_points": [] if thrust is None else thrust.tolist()}
    try:
        options = {"utilisation": task["utilisation"]} if task.get("utilisation", "linear") != "linear" else {}
        problem = DesignProblem(task["nodes"], task["elements"], task["faces"], supports, t=task["thickness"],
                                limits=Limits(deflection=task["deflection_limit"]), **options)
        result = size_diameter(problem, D_max=task["D_max"])
    except MechanismError as exc:
        return dict(base, status=f"mechanism: {exc}", seconds=time.perf_counter() - t0)
    ev = result.evaluation
    values = {"deflection": ev.deflection, "utilisation": ev.utilisation,
              "buckling_factor": ev.buckling_factor if math.isfinite(ev.buckling_factor) else None,
              "evaluations": result.evaluations}
    if not result.feasible:
        why = ", ".join(result.violated) or "a constraint"
        return dict(base, **values, status=f"infeasible: {why} still fails at D_max = {task['D_max']:g} m",
                    seconds=time.perf_counter() - t0)
    return dict(base, **values, status="ok", mass=result.mass / 1e3, D=result.D, governing=result.governing,
                model=_frame_model(problem, result.D, supports), seconds=time.perf_counter() - t0)


def _frame_model(problem, D: float, supports: np.ndarray) -> dict:
    from topofind.analysis.frame import FrameModel
    from topofind.analysis.model_io import frame_model_to_dict
    from topofind.analysis.sections import G_ACC

    sysm, mat = problem.system, problem.material
    sec = problem.section(D)
    F, _, _ = problem.cases.vectors(sysm, float(mat.rho * G_ACC * sec.A))
    k = problem.cases.combination_names.index("ULS0")
    loads = (F @ problem.cases.combinations[k]).reshape(-1, 6)
    model = FrameModel(sysm.nodes, sysm.elements, sec, mat, supports=supports, loads=loads)
    return frame_model_to_dict(model)


# ------------------------------------------------------------------------------ executor tasks


def _refusal(exc: TopofindError) -> dict:
    return {"error": str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__}


def geometry_stage(task: dict) -> dict:
    """`run_geometry` as an executor task: ``{"result": ...}``, or ``{"error": why}`` when the design
    is refused. A refusal travels back as text: an exception raised while handling another carries
    it along, and that one (a lark parser state, say) may not pickle across processes."""
    try:
        return {"result": run_geometry(task)}
    except TopofindError as exc:
        return _refusal(exc)


def sizing_stage(task: dict) -> dict:
    """`run_sizing` as an executor task (see `geometry_stage`)."""
    try:
        return {"result": run_sizing(task)}
    except TopofindError as exc:
        return _refusal(exc)


# ---------------------------------------------------------------------------------------- tests


def geometry_task_for_tests(start: dict, **overrides) -> dict:
    """A small flat geometry task with the study defaults (for doctests and tests)."""
    task = {
        "start": start, "sequence": "", "rules_dirs": [], "source": {}, "target_length": 2.0,
        "pattern": "quad", "relax_iterations": 5, "damping": 0.5, "planarity": "segments",
        "conditions": {"M1": "boundary", "M3": "corners"},
        "structure": {"thickness": 0.01, "deflection_limit": 0.06, "utilisation": "linear", "D_max": 1.0},
    }
    task.update(overrides)
    return task



