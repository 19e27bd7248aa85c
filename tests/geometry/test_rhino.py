"""Rhino .3dm round trip (optional extra `rhino`)."""

from __future__ import annotations

import numpy as np
import pytest

rhino3dm = pytest.importorskip("rhino3dm")

from topofind.engine.topology import singularity_census  # noqa: E402
from topofind.errors import InputError  # noqa: E402
from topofind.geometry.decomposition import decompose  # noqa: E402
from topofind.geometry.rhino import read_3dm, write_3dm  # noqa: E402


def l_shape_3dm(path, with_point=True):
    pl = rhino3dm.Polyline(0)
    for x, y in [(0, 0), (8, 0), (8, 4), (4, 4), (4, 8), (0, 8), (0, 0)]:
        pl.Add(x, y, 0)
    brep = rhino3dm.Brep.CreateTrimmedPlane(rhino3dm.Plane.WorldXY(), pl.ToPolylineCurve())
    model = rhino3dm.File3dm()
    model.Objects.AddBrep(brep)
    if with_point:
        model.Objects.AddPoint(rhino3dm.Point3d(2, 2, 0))
    assert model.Write(str(path), 7)


def test_read_trimmed_surface_and_points(tmp_path):
    p = tmp_path / "l.3dm"
    l_shape_3dm(p)
    dom, srf = read_3dm(p)
    assert dom.euler() == 1 and len(dom.holes) == 0
    assert np.allclose(dom.points, [[2, 2]], atol=1e-6)
    corners = {(round(x, 6), round(y, 6)) for x, y in dom.outer}
    assert {(0, 0), (8, 0), (8, 4), (4, 4), (4, 8), (0, 8)} <= corners
    m = decompose(dom, surface=srf).mesh
    # the L of tests/data/domains with a pole: the elbow node stays, the pole is full
    assert len(m.poles()) == 1 and m.euler() == 1
    assert singularity_census(m)["boundary"] == {2: 5}
    xyz = np.array([m.vertex[v]["surface_xyz"] for v in m.vertices()])
    assert np.allclose(xyz[:, 2], 0.0)


def test_write_mesh_and_edges(tmp_path):
    p = tmp_path / "l.3dm"
    l_shape_3dm(p, with_point=False)
    dom, srf = read_3dm(p)
    m = decompose(dom, surface=srf).mesh
    out = tmp_path / "out.3dm"
    write_3dm(m, out)
    model = rhino3dm.File3dm.Read(str(out))
    geos = [o.Geometry for o in model.Objects]
    meshes = [g for g in geos if isinstance(g, rhino3dm.Mesh)]
    curves = [g for g in geos if isinstance(g, rhino3dm.Curve)]
    assert len(meshes) == 1 and len(meshes[0].Vertices) == m.number_of_vertices()
    assert len(meshes[0].Faces) == m.number_of_faces()
    assert len(curves) == m.number_of_edges()


def test_unreadable_file(tmp_path):
    p = tmp_path / "x.3dm"
    p.write_bytes(b"garbage")
    with pytest.raises(InputError, match="cannot read this .3dm file"):
        read_3dm(p)


def test_read_plan_curves_as_true_curves(tmp_path):
    """Closed curves without a surface: a plan domain, the curves read as they are."""
    from topofind.geometry.curves import CurveLoop

    model = rhino3dm.File3dm()
    pl = rhino3dm.Polyline(5)
    for x, y in [(-10, -8), (10, -8), (10, 8), (-10, 8), (-10, -8)]:
        pl.Add(x, y, 0)
    model.Objects.AddPolyline(pl)
    model.Objects.AddCurve(rhino3dm.ArcCurve.CreateFromCircle(rhino3dm.Circle(rhino3dm.Point3d(1, 0.5, 0), 3.0)))
    model.Objects.AddCurve(rhino3dm.NurbsCurve.CreateFromCircle(rhino3dm.Circle(rhino3dm.Point3d(-6, 0, 0), 1.5)))
    ellipse = rhino3dm.NurbsCurve.CreateFromCircle(rhino3dm.Circle(rhino3dm.Point3d(0, 0, 0), 1.0))
    ellipse.Transform(rhino3dm.Transform.Scale(rhino3dm.Plane.WorldXY(), 1.5, 1.0, 1.0))
    ellipse.Transform(rhino3dm.Transform.Translation(7, -4, 0))
    model.Objects.AddCurve(ellipse)
    path = tmp_path / "plan.3dm"
    model.Write(str(path), 7)
    domain, srf = read_3dm(path)
    assert srf is None and len(domain.holes) == 3 and domain.is_exact()
    kinds = sorted(p.kind for c in domain.loop_curves[1:] for p in c.pieces)
    assert kinds == ["circle", "circle", "nurbs"]  # the NURBS circle read as the circle it is, not the ellipse
    P = np.array([[5.0, 0.5], [1.0, 9.0], [-6.0, 3.0]])
    for centre, radius in [((1, 0.5), 3.0), ((-6, 0), 1.5)]:
        circle = next(c for c in domain.loop_curves[1:] if np.allclose(getattr(c.pieces[0], "c", None), centre))
        assert circle.pieces[0].kind == "circle" and abs(circle.pieces[0].r - radius) < 1e-12
        assert np.allclose(np.hypot(*(circle.closest(P) - centre).T), radius, atol=1e-12)
    nurbs = next(c for c in domain.loop_curves[1:] if c.pieces[0].kind == "nurbs")
    assert np.abs(np.hypot(*((nurbs.polygon - (7, -4)) / (1.5, 1.0)).T) - 1.0).max() < 1e-9  # an exact ellipse
    assert isinstance(nurbs, CurveLoop)
