"""Rhino .3dm input and output through rhino3dm (the optional ``rhino`` extra).

Reading a plan domain: without any surface, the file's closed curves are the loops (the largest
the outer one, the others holes), read as the curves they are (`curve_pieces`: lines, arcs and
circles, polylines, NURBS curves, poly-curves of them), point objects the point features.

Reading: the first trimmed surface (a Brep face) or surface of the file gives the surface (as a
`NurbsSurface`) and the domain in its parameter space: the loops' edge curves are sampled and
mapped to (u, v) by closest point (rhino3dm exposes neither the trims' 2-D curves nor a closest
point, so both are computed here, vectorised: a grid search then Gauss-Newton steps). Point
objects become point features, mapped the same way.

Writing: the coarse mesh as a mesh object (surface coordinates when present) and each coarse edge
as a polyline curve.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np

from topofind.engine.attributes import edge_polylines, position
from topofind.errors import InputError

__all__ = ["read_3dm", "write_3dm", "require_rhino3dm", "curve_pieces"]


def require_rhino3dm():
    try:
        import rhino3dm
    except ImportError:
        raise InputError(
            "reading or writing .3dm files needs rhino3dm: pip install 'topofind[rhino]'"
        ) from None
    return rhino3dm


def _xyzw(p) -> list:
    return [p.X, p.Y, p.Z, getattr(p, "W", 1.0)]


def _nurbs_from_rhino(ns, name: str = "rhino surface"):
    from .surfaces import NurbsSurface

    nu, nv = ns.Points.CountU, ns.Points.CountV
    H = np.array([[_xyzw(ns.Points[i, j]) for j in range(nv)] for i in range(nu)], float)
    if H.shape[2] == 4:
        W = H[..., 3]
        P = H[..., :3] / W[..., None]
    else:
        W = np.ones((nu, nv))
        P = H[..., :3]
    ku = [ns.KnotsU[k] for k in range(len(ns.KnotsU))]
    kv = [ns.KnotsV[k] for k in range(len(ns.KnotsV))]
    return NurbsSurface(ns.OrderU - 1, ns.OrderV - 1, ku, kv, P, W, name=name)


def closest_parameters(srf, pts: np.ndarray, iterations: int = 12) -> np.ndarray:
    """(u, v) of the closest surface points to ``pts`` (n, 3): grid search, then Gauss-Newton."""
    from scipy.spatial import cKDTree

    u0, u1, v0, v1 = srf.bounds
    g = 96
    U, V = np.meshgrid(np.linspace(u0, u1, g), np.linspace(v0, v1, g), indexing="ij")
    grid = np.column_stack([U.ravel(), V.ravel()])
    _, idx = cKDTree(srf.evaluate(grid)).query(pts)
    uv = grid[idx].copy()
    hu, hv = 1e-6 * (u1 - u0), 1e-6 * (v1 - v0)
    for _ in range(iterations):
        S = srf.evaluate(uv)
        Su = (srf.evaluate(np.clip(uv + [hu, 0], [u0, v0], [u1, v1])) - srf.evaluate(np.clip(uv - [hu, 0], [u0, v0], [u1, v1]))) / (2 * hu)
        Sv = (srf.evaluate(np.clip(uv + [0, hv], [u0, v0], [u1, v1])) - srf.evaluate(np.clip(uv - [0, hv], [u0, v0], [u1, v1]))) / (2 * hv)
        r = S - pts
        a = (Su * Su).sum(1)
        b = (Su * Sv).sum(1)
        c = (Sv * Sv).sum(1)
        gu = (Su * r).sum(1)
        gv = (Sv * r).sum(1)
        det = a * c - b * b
        ok = np.abs(det) > 1e-300
        du = np.where(ok, -(c * gu - b * gv) / np.where(ok, det, 1), 0.0)
        dv = np.where(ok, -(a * gv - b * gu) / np.where(ok, det, 1), 0.0)
        uv = np.column_stack([np.clip(uv[:, 0] + du, u0, u1), np.clip(uv[:, 1] + dv, v0, v1)])
    return uv


def _sample_curve(crv, n: int = 48) -> np.ndarray:
    import rhino3dm

    if isinstance(crv, rhino3dm.PolylineCurve):
        return np.array([_xyzw(crv.Point(i))[:3] for i in range(crv.PointCount)], float)
    d = crv.Domain
    ts = np.linspace(d.T0, d.T1, n + 1)
    return np.array([_xyzw(crv.PointAt(t))[:3] for t in ts], float)


def curve_pieces(crv, what: str = "curve") -> list:
    """The pieces (`topofind.geometry.curves`) of a plan Rhino curve, as the curves they are: a
    line, an arc or circle (a rational NURBS circle or arc too, `as_circle`), a polyline, a NURBS
    curve, or a poly-curve of those (z dropped)."""
    import rhino3dm

    from .curves import Arc, Circle, Nurbs, Polyline, Segment, as_circle

    if isinstance(crv, rhino3dm.PolyCurve):
        return [p for i in range(crv.SegmentCount) for p in curve_pieces(crv.SegmentCurve(i), what)]
    if isinstance(crv, rhino3dm.LineCurve):
        a, b = crv.PointAtStart, crv.PointAtEnd
        return [Segment((a.X, a.Y), (b.X, b.Y))]
    if isinstance(crv, rhino3dm.ArcCurve):
        arc = crv.Arc
        c = arc.Center
        if crv.IsCompleteCircle:
            return [Circle((c.X, c.Y), arc.Radius)]
        a, b = crv.PointAtStart, crv.PointAtEnd
        ccw = arc.Plane.ZAxis.Z >= 0  # the arc turns counter-clockwise about its plane's normal
        return [Arc((c.X, c.Y), (a.X, a.Y), (b.X, b.Y), ccw=ccw)]
    if isinstance(crv, rhino3dm.PolylineCurve):
        return [Polyline(_sample_curve(crv)[:, :2])]
    ncrv = crv if isinstance(crv, rhino3dm.NurbsCurve) else crv.ToNurbsCurve()
    if ncrv is None:
        raise InputError(f"{what}: a curve without a NURBS form")
    pts = [ncrv.Points[i] for i in range(len(ncrv.Points))]
    w = [getattr(p, "W", 1.0) for p in pts]
    xy = [[p.X / wi, p.Y / wi] if ncrv.IsRational else [p.X, p.Y] for p, wi in zip(pts, w)]
    knots = [ncrv.Knots[i] for i in range(len(ncrv.Knots))]
    return [as_circle(Nurbs(ncrv.Order - 1, knots, xy, w if ncrv.IsRational else None))]  # a NURBS circle: a circle


def _plan_domain(curves, points, name: str):
    """A plan domain from closed Rhino curves: the one of largest area is the outer loop, the
    others holes; every loop as its true curves."""
    from .curves import CurveLoop
    from .domain import Domain, signed_area

    loops = []
    for i, crv in enumerate(curves):
        try:
            loops.append(CurveLoop(curve_pieces(crv, f"curve {i}")))
        except InputError as exc:
            raise InputError(f"{name}: curve {i}: {exc}") from None
    if not loops:
        raise InputError(f"{name}: no surface, trimmed surface or closed curve in the file")
    order = sorted(range(len(loops)), key=lambda i: -abs(signed_area(loops[i].polygon)))
    data = {"outer": loops[order[0]].to_json(), "holes": [loops[i].to_json() for i in order[1:]]}
    if points:
        data["points"] = [p[:2] for p in points]
    data["name"] = os.path.splitext(os.path.basename(name))[0]
    return Domain.from_dict(data, source=name)


def read_3dm(path: str | os.PathLike):
    """(Domain, NurbsSurface) from a .3dm file.

    Raises
    ------
    InputError
        If rhino3dm is missing, the file cannot be read, or it holds no surface.
    """
    rhino3dm = require_rhino3dm()
    from .domain import Domain

    name = os.fspath(path)
    if not os.path.exists(name):
        raise InputError(f"{name}: no such file")
    model = rhino3dm.File3dm.Read(name)
    if model is None:
        raise InputError(f"{name}: cannot read this .3dm file (not a Rhino file, or damaged)")
    face = brep = surface = None
    points, curves = [], []
    for obj in model.Objects:
        geo = obj.Geometry
        if isinstance(geo, rhino3dm.Curve) and geo.IsClosed:
            curves.append(geo)
        elif isinstance(geo, rhino3dm.Brep) and brep is None and len(geo.Faces):
            brep, face = geo, geo.Faces[0]
        elif isinstance(geo, rhino3dm.Surface) and surface is None:
            surface = geo
        elif isinstance(geo, rhino3dm.Point):
            loc = geo.Location
            points.append([loc.X, loc.Y, loc.Z])
    if face is None and surface is None:  # a plan domain drawn as closed curves
        return _plan_domain(curves, points, name), None
    base = face.UnderlyingSurface() if face is not None else surface
    ns = base.ToNurbsSurface()
    if ns is None:
        raise InputError(f"{name}: the surface has no NURBS form")
    srf = _nurbs_from_rhino(ns, name=os.path.basename(name))
    if face is None:
        dom = srf.parameter_domain()
        data = dom.to_dict()
    else:
        outer, holes = None, []
        for loop in face.Loops:
            pts = []
            for trim in loop.Trims:
                if trim.EdgeIndex < 0:
                    continue
                seg = _sample_curve(brep.Edges[trim.EdgeIndex])
                if trim.IsReversed:
                    seg = seg[::-1]
                pts.append(seg[:-1])
            if not pts:
                continue
            xyz = np.vstack(pts)
            uv = closest_parameters(srf, xyz)
            keep = np.r_[True, np.linalg.norm(np.diff(uv, axis=0), axis=1) > 1e-12]
            uv = uv[keep]
            if str(loop.LoopType).endswith("Outer"):
                outer = uv.tolist()
            else:
                holes.append(uv.tolist())
        if outer is None:
            raise InputError(f"{name}: the trimmed surface has no outer loop")
        data = {"outer": outer, "holes": holes}
    if points:
        data["points"] = closest_parameters(srf, np.array(points, float)).tolist()
    data["name"] = os.path.splitext(os.path.basename(name))[0]
    return Domain.from_dict(data, source=name), srf


def write_3dm(mesh, path: str | os.PathLike) -> None:
    """Write the coarse mesh as a mesh object and its edges as polyline curves (atomically)."""
    rhino3dm = require_rhino3dm()
    model = rhino3dm.File3dm()
    keys = mesh.vertices()
    index = {k: i for i, k in enumerate(keys)}
    rm = rhino3dm.Mesh()
    for k in keys:
        x, y, z = position(mesh, k)
        rm.Vertices.Add(float(x), float(y), float(z))
    for f in mesh.faces():
        c = [index[v] for v in mesh.face[f]]
        if len(c) == 4:
            rm.Faces.AddFace(*c)
        else:
            rm.Faces.AddFace(c[0], c[1], c[2])
    model.Objects.AddMesh(rm)
    polys = edge_polylines(mesh, surface=True) or edge_polylines(mesh)
    for u, v in mesh.edges():
        pl = polys.get(f"{u}-{v}")
        if pl is None:
            pl = [position(mesh, u), position(mesh, v)]
        line = rhino3dm.Polyline(0)
        for p in pl:
            line.Add(float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0)
        model.Objects.AddCurve(line.ToPolylineCurve())
    target = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(target))
    fd, tmp = tempfile.mkstemp(prefix=".topofind.", suffix=".3dm", dir=folder)
    os.close(fd)
    try:
        if not model.Write(tmp, 7):
            raise InputError(f"{target}: rhino3dm could not write the file")
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
