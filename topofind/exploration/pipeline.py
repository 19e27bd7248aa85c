"""One design, stage by stage: the pipeline `design`, `explore` and `search` share.

The stages are typed functions, each taking the previous one's output:

* `edit_coarse` — the rule sequence on the start topology (refused: `RuleRefused`);
* `place_on_source` — the edited boundary refitted on the design boundary (`fit_boundary`), the
  mesh mapped onto the surface;
* `densify_coarse` — the dense quad mesh, one density per strip;
* `relax_on_source` — relaxed on the surface, the boundary sliding on the source's curves;
* `pattern_of` — a Conway operator on the relaxed dense mesh, relaxed again.

`design_geometry` composes them into a `DesignGeometry` (`topofind design` writes each stage's
file and picture from it); `run_geometry` measures the fabrication metrics on top, for a study
(a `GeometryResult`); `run_sizing` sizes one support condition (a `SizingResult`). Tasks and
results are dataclasses of JSON-able values and numpy arrays: any `concurrent.futures.Executor`
(a process pool, a Dask cluster) can run them. Nothing here knows of files, caches or the CLI.

Examples
--------
>>> from topofind.engine.examples import grid
>>> from topofind.formats.topofind_json import mesh_to_dict
>>> task = geometry_task_for_tests(mesh_to_dict(grid(2, 2, size=8.0)))
>>> geo = run_geometry(task)
>>> geo.counts["dense_faces"], round(geo.metrics["C"], 6)
(64, 0.0)
>>> out = run_sizing(sizing_task(geo, "M1", task))
>>> out.status.value, out.governing in ("deflection", "utilisation", "buckling", "minimum diameter")
('ok', True)
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass, field

import numpy as np

from topofind.errors import InputError, RuleRefused, TopofindError
from topofind.geometry.domain import signed_area

from .records import GeometryResult, SizingResult, Status
from .source import Source, resolve_source

__all__ = ["GeometryTask", "Structure", "SizingTask", "DesignGeometry", "edit_coarse", "place_on_source",
           "densify_coarse", "relax_on_source", "pattern_of", "design_geometry", "geometry_stage", "sizing_stage",
           "run_geometry", "run_sizing", "sizing_task", "thrust_locations", "thrust_point_indices",
           "geometry_task_for_tests", "rule_library"]

#: turning angle [degrees] above which an outer-boundary vertex is a corner (for "corners" thrust)
CORNER_ANGLE = 30.0


# --------------------------------------------------------------------------------------- tasks


@dataclass(frozen=True)
class GeometryTask:
    """The geometry of one design: the start topology (topofind mesh JSON dict), the rule
    ``sequence`` (with the extra ``rules_dirs`` and the digest of every rule file), the
    ``source`` (``{"example": ...}`` or ``{"domain": path, "surface": path}``), the density
    (``target_length``, or ``density``: one subdivision count for every strip), the ``pattern``
    (``"quad"`` or Conway operators), the relaxation and the planarity measure."""

    start: dict
    sequence: str = ""
    rules_dirs: tuple = ()
    rules_digest: str = ""
    source: dict = field(default_factory=dict)
    target_length: float = 2.0
    density: int | None = None
    pattern: str = "quad"
    relax_iterations: int = 100
    damping: float = 0.5
    embedding: str = "tutte"  # "rules": the paper-era positions the rules left
    fold_guard: bool = True
    planarity: str = "segments"

    def key_fields(self) -> dict:
        """What the geometry's result depends on (the cache key), the rule folders' paths aside
        (their files' digest is in it)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "rules_dirs"}


@dataclass(frozen=True)
class Structure:
    """The sizing settings a study shares: wall ``thickness`` [m], SLS ``deflection_limit`` [m],
    ULS ``utilisation`` check (``"linear"`` or ``"ec3"``), largest diameter ``D_max`` [m]."""

    thickness: float = 0.04
    deflection_limit: float = 0.06
    utilisation: str = "linear"
    D_max: float = 2.0


@dataclass(frozen=True)
class SizingTask:
    """One support condition (``condition`` named, thrust ``where``) of a design whose geometry is done."""

    condition: str
    where: object
    geometry: GeometryResult
    structure: Structure


# ------------------------------------------------------------------------------------- stages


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


def edit_coarse(start, sequence: str, library):
    """The start topology (a `QuadMesh`, edited in place) after ``sequence``; a valid quad mesh.

    Raises
    ------
    RuleRefused
        The sequence does not apply (the refusal names the step).
    """
    from topofind.engine.runner import Runner
    from topofind.engine.validity import problems

    if sequence:
        report = Runner(library).run(start, sequence)
        if report.stop_reason != "completed":
            raise RuleRefused(f"sequence {sequence!r}: {report.message}", kind="no_match")
    bad = problems(start)
    if bad:
        raise InputError(f"the coarse mesh is not a valid quad mesh: {bad[0]}")
    return start


def place_on_source(mesh, source: Source, embedding: str = "tutte"):
    """The edited coarse mesh on the design: its boundary refitted on the source's curves (the
    rules move boundary vertices), its vertices re-placed by a convex-combination (Tutte) map
    (``embedding="tutte"``, fold-free; ``"rules"`` keeps the positions the rules left, as in the
    paper), then mapped onto the surface. Returns ``(mesh, Embedding or None)``."""
    curves = source.curves()
    if curves:
        from topofind.geometry.remap import fit_boundary

        mesh = fit_boundary(mesh, curves)
    placed = None
    if embedding == "tutte":
        from topofind.geometry.embedding import embed

        mesh, placed = embed(mesh)
    if source.surface is not None:
        from topofind.geometry.surfaces import apply_surface

        apply_surface(mesh, source.surface)
    return mesh, placed


def densify_coarse(mesh, target_length: float | None = None, density: int | None = None, curves=None,
                   at_least_two=()):
    """The dense quad mesh (curved edges followed, boundary vertices on the true ``curves`` when
    given), at ``density`` for every strip or by ``target_length``; the strips of the edges
    ``at_least_two`` (`Embedding.flat_edges`) get a density of 2 at least."""
    from topofind.dense.densify import densify, edge_strip_index, strip_densities
    from topofind.engine.strips import collect_strips

    size = {"density": int(density)} if density else {"target_length": float(target_length)}
    overrides = None
    if at_least_two:
        by_edge = edge_strip_index(collect_strips(mesh))
        dens = strip_densities(mesh, curved=True, **size)
        overrides = {e: max(2, dens[by_edge[e]]) for e in at_least_two}
    return densify(mesh, curved=True, curves=curves, overrides=overrides, **size)


def relax_on_source(vertices, faces, source: Source, fixed, iterations: int, damping: float, fold_guard: bool = True):
    """Relaxed on the source's surface, the boundary sliding on its curves, no face inverted in
    plan with ``fold_guard`` (a `RelaxResult`)."""
    from topofind.relaxation.smoothing import relax

    return relax(np.asarray(vertices, float), faces, source.surface, fixed=fixed, curves=source.curves(),
                 iterations=iterations, damping=damping, fold_guard=fold_guard)


def pattern_of(dense, X: np.ndarray, op: str, source: Source, iterations: int, damping: float,
               fold_guard: bool = True):
    """The pattern of operator(s) ``op`` on the dense mesh at the relaxed positions ``X``, and its
    own relaxation: ``(Pattern, RelaxResult)``."""
    from topofind.patterns import apply_operator
    from topofind.patterns.pattern import as_pattern

    base = as_pattern(dense)
    base.vertices = X
    pattern = apply_operator(op, base)
    return pattern, relax_on_source(pattern.vertices, pattern.faces.tolist(), source, None, iterations, damping,
                                    fold_guard)


@dataclass
class DesignGeometry:
    """The stages of one design: the edited coarse mesh on the design (``coarse``), the ``dense``
    mesh, its relaxation ``relaxed`` and per operator the ``patterns`` ``(Pattern, RelaxResult)``."""

    coarse: object
    dense: object
    relaxed: object
    patterns: dict
    embedding: object = None  # what the Tutte embedding had to repair (None: the rules' positions kept)


def design_geometry(start, source: Source, *, sequence: str = "", library=None, target_length=None,
                    density=None, patterns=(), relax_iterations: int = 20, damping: float = 0.5,
                    embedding: str = "tutte", fold_guard: bool = True) -> DesignGeometry:
    """One design through the geometry stages (see the module docstring); ``start`` is edited in place."""
    if library is None:
        library = rule_library()
    mesh, placed = place_on_source(edit_coarse(start, sequence, library), source, embedding)
    dense = densify_coarse(mesh, target_length, density, source.exact_curves(), placed.flat_edges if placed else ())
    if placed is not None:  # a Coons patch may still fold next to a curved boundary: untangle it
        from topofind.geometry.embedding import untangle

        pinned = dense.boundary | dense.fixed
        pinned[dense.poles] = dense.boundary[dense.poles]  # an interior pole moves with its fan
        dense.vertices[:, :2], placed.dense_folds, _ = untangle(dense.vertices, dense.faces, pinned)
    relaxed = relax_on_source(dense.vertices, dense.faces, source, np.flatnonzero(dense.fixed), relax_iterations,
                              damping, fold_guard)
    out = {op: pattern_of(dense, relaxed.vertices, op, source, relax_iterations, damping, fold_guard)
           for op in patterns}
    return DesignGeometry(mesh, dense, relaxed, out, placed)


# ------------------------------------------------------------------------------------ geometry


def _edges(faces) -> np.ndarray:
    """Unique undirected edges ``(m, 2)`` of faces given as index lists."""
    from topofind.polygons import group_faces

    pairs = [np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2) for _, F in group_faces(faces).groups.values()]
    return np.unique(np.sort(np.vstack(pairs), axis=1), axis=0)


def _boundary_loops(vertices, faces) -> list[np.ndarray]:
    from topofind.polygons import PolyMesh, pad_faces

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


def run_geometry(task: GeometryTask) -> GeometryResult:
    """Rules, dense mesh, relaxation, pattern and fabrication metrics of one design of a study.

    Raises
    ------
    RuleRefused
        The sequence does not apply to the start topology.
    InputError
        A stage refuses its input (bad density, diverging relaxation, ...).
    """
    from topofind.formats.topofind_json import mesh_from_dict, mesh_to_dict
    from topofind.metrics.fabrication import fabrication_metrics, face_planarity, face_skewness

    t0 = time.perf_counter()
    source = resolve_source(**task.source)
    ops = () if task.pattern == "quad" else (task.pattern,)
    stages = design_geometry(mesh_from_dict(task.start, "start topology"), source, sequence=task.sequence,
                             library=rule_library(task.rules_dirs, task.rules_digest) if task.sequence else None,
                             target_length=task.target_length, density=task.density, patterns=ops,
                             relax_iterations=task.relax_iterations, damping=task.damping,
                             embedding=task.embedding, fold_guard=task.fold_guard)
    mesh, dense = stages.coarse, stages.dense
    if ops:
        pattern, relaxed = stages.patterns[task.pattern]
        faces, vertex_singular, X = pattern.faces.tolist(), pattern.vertex_singular, relaxed.vertices
    else:
        faces, vertex_singular, X = dense.faces, dense.vertex_singular(), stages.relaxed.vertices
    fm = fabrication_metrics(X, faces, planarity=task.planarity)
    loops = _boundary_loops(X, faces)
    curves = source.curves()
    outline = (np.asarray(max(curves, key=lambda c: abs(signed_area(np.asarray(c)))))[:, :2] if curves
               else _coarse_outline(mesh))
    edges = _edges(faces)
    drawing = _drawing(mesh, X, edges, vertex_singular)
    counts = {
        "inverted_faces": _inverted_faces(X, faces),
        "coarse_vertices": mesh.number_of_vertices(), "coarse_faces": mesh.number_of_faces(),
        "dense_vertices": int(len(X)), "dense_faces": int(len(faces)), "beams": int(len(edges)),
        "poles": len(mesh.poles()), "singularities": len(drawing["coarse"]["singular"]),
    }
    counts.update(_quality(X, faces, curves, source.surface, stages.embedding))
    return GeometryResult(
        coarse=mesh_to_dict(mesh), vertices=X, faces=[list(map(int, f)) for f in faces], edges=edges,
        metrics={k: float(getattr(fm, k)) for k in ("C", "S", "L", "L_relative")},
        per_face={"C": face_planarity(X, faces, planarity=task.planarity).tolist(),
                  "S": face_skewness(X, faces).tolist()},
        loops=loops, outline=np.asarray(outline, float)[:, :2],
        boundary=np.unique(np.concatenate(loops)), counts=counts, drawing=drawing,
        seconds=time.perf_counter() - t0,
    )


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


def _drawing(mesh, X: np.ndarray, edges: np.ndarray, vertex_singular) -> dict:
    """The gallery's view of a design: the coarse mesh where the pattern is, and the pattern."""
    from topofind.engine.topology import is_singular

    ckeys = sorted(mesh.vertex)
    cindex = {k: i for i, k in enumerate(ckeys)}
    return {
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


def _inverted_faces(X: np.ndarray, faces) -> int:
    """Faces whose plan orientation is reversed (folded by the layout or the relaxation)."""
    count = 0
    from topofind.polygons import group_faces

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


def sizing_task(geometry: GeometryResult, condition: str, task) -> SizingTask:
    """The sizing task of one support condition of a design whose geometry is done; ``task``
    carries ``conditions`` (name -> thrust) and ``structure`` (a `Structure`)."""
    return SizingTask(condition, task.conditions[condition], geometry, task.structure)


def run_sizing(task: SizingTask) -> SizingResult:
    """Size the tube diameter of one design under one support condition.

    The pattern's boundary vertices are held vertically, the thrust points (see
    `thrust_point_indices`) horizontally too; the paper's seven load cases and ten combinations
    act. The result's status is OK (with the mass, the governing constraint and the frame model
    at ``D`` with its load cases, combinations and limits), INFEASIBLE or MECHANISM, with a
    message.
    """
    from topofind.analysis.frame import MechanismError
    from topofind.analysis.sizing import DesignProblem, Limits, size_diameter, support_conditions

    t0 = time.perf_counter()
    geo, st = task.geometry, task.structure
    n = len(geo.vertices)
    boundary = np.zeros(n, bool)
    boundary[np.asarray(geo.boundary, np.int64)] = True
    where = task.where
    thrust = None if isinstance(where, str) and where == "boundary" else \
        thrust_point_indices(geo.vertices, geo.loops, where, geo.outline)
    supports = support_conditions(boundary, thrust)
    base = SizingResult(task.condition, Status.OK, thrust_points=[] if thrust is None else thrust.tolist())
    try:
        options = {"utilisation": st.utilisation} if st.utilisation != "linear" else {}
        problem = DesignProblem(geo.vertices, geo.edges, geo.faces, supports, t=st.thickness,
                                limits=Limits(deflection=st.deflection_limit), **options)
        result = size_diameter(problem, D_max=st.D_max)
    except MechanismError as exc:
        return dataclasses.replace(base, status=Status.MECHANISM, message=str(exc), seconds=time.perf_counter() - t0)
    ev = result.evaluation
    values = dict(deflection=ev.deflection, utilisation=ev.utilisation,
                  buckling_factor=ev.buckling_factor if math.isfinite(ev.buckling_factor) else None,
                  evaluations=result.evaluations,
                  per_combination={k: (v if math.isfinite(v) else None) for k, v in ev.per_combination.items()})
    if not result.feasible:
        why = ", ".join(result.violated) or "a constraint"
        return dataclasses.replace(base, **values, status=Status.INFEASIBLE,
                                   message=f"{why} still fails at D_max = {st.D_max:g} m",
                                   seconds=time.perf_counter() - t0)
    return dataclasses.replace(base, **values, mass=result.mass / 1e3, D=result.D, governing=result.governing,
                               model=_frame_model(problem, result.D, supports), seconds=time.perf_counter() - t0)


def _frame_model(problem, D: float, supports: np.ndarray) -> dict:
    """The sized frame as a model file that says what sizing checked: its load cases (the
    self-weight as a uniform load on the beams, as sizing applies it), combinations and limits;
    `topofind frame` reproduces the design's deflection, utilisation and buckling factor from it."""
    from topofind.analysis.frame import FrameModel
    from topofind.analysis.model_io import DesignChecks, frame_model_to_dict

    sysm = problem.system
    model = FrameModel(sysm.nodes, sysm.elements, problem.section(D), problem.material, supports=supports)
    checks = DesignChecks(problem.cases, problem.limits.deflection, problem.deflection_measure,
                          problem.utilisation_method, problem.buckling_curve)
    return frame_model_to_dict(model, checks)


# ------------------------------------------------------------------------------ executor tasks


def _refusal(exc: TopofindError) -> dict:
    return {"error": str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__}


def geometry_stage(task: GeometryTask) -> dict:
    """`run_geometry` as an executor task: ``{"result": GeometryResult}``, or ``{"error": why}``
    when the design is refused. A refusal travels back as text: an exception raised while
    handling another carries it along, and that one (a lark parser state, say) may not pickle
    across processes."""
    try:
        return {"result": run_geometry(task)}
    except TopofindError as exc:
        return _refusal(exc)


def sizing_stage(task: SizingTask) -> dict:
    """`run_sizing` as an executor task (see `geometry_stage`)."""
    try:
        return {"result": run_sizing(task)}
    except TopofindError as exc:
        return _refusal(exc)


# ---------------------------------------------------------------------------------------- tests


@dataclass(frozen=True)
class _TestTask(GeometryTask):
    conditions: dict = field(default_factory=lambda: {"M1": "boundary", "M3": "corners"})
    structure: Structure = Structure(thickness=0.01, deflection_limit=0.06, utilisation="linear", D_max=1.0)


def geometry_task_for_tests(start: dict, **overrides):
    """A small flat geometry task with the study defaults, and the ``conditions`` and
    ``structure`` `sizing_task` reads (for doctests and tests)."""
    base = dict(start=start, sequence="", rules_dirs=(), source={}, target_length=2.0, pattern="quad",
                relax_iterations=5, damping=0.5, planarity="segments")
    base.update(overrides)
    if isinstance(base.get("structure"), dict):
        base["structure"] = Structure(**base["structure"])
    return _TestTask(**base)
