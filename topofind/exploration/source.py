"""Where a design's domain and surface come from: one answer for `design`, `explore` and `search`.

`resolve_source` turns what the user gave (the paper's example, a domain file, a surface file)
into a `Source`: the domain to decompose, the surface the patterns lie on and the boundary curves
the relaxation slides on. `start_topology` builds the coarse mesh every design starts from.

Examples
--------
>>> bm = resolve_source(example="british-museum")
>>> bm.name, bm.surface is not None, len(bm.curves())
('british-museum', True, 2)
>>> resolve_source().curves() is None
True
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from topofind.errors import InputError

__all__ = ["Source", "resolve_source", "start_topology", "EXAMPLES"]

EXAMPLES = ("british-museum",)


@dataclass(frozen=True)
class Source:
    """A design's geometry source: ``domain`` (a `topofind.geometry.domain.Domain`, or None),
    ``surface`` (a height field or NURBS surface, or None: flat) and a ``name`` for messages."""

    name: str
    domain: object | None = None
    surface: object | None = None

    def curves(self) -> list[np.ndarray] | None:
        """The boundary curves the relaxation slides on: the domain's loops, in plan on a height
        field, at z = 0 without a surface (the pattern is then relaxed in 3-D), none on a NURBS
        surface (its domain is in (u, v))."""
        if self.domain is None or getattr(self.surface, "kind", None) == "nurbs":
            return None
        curves = self.domain.boundary_curves()  # the true curves (segments, arcs, circles, NURBS) or polylines
        if self.surface is None:
            curves = [np.column_stack([np.asarray(c)[:, :2], np.zeros(len(c))]) for c in curves]
        return curves

    def exact_curves(self):
        """The true boundary curves, when the domain gives some (else None: densification follows
        the coarse mesh's polylines)."""
        curves = self.curves()
        return curves if curves and any(getattr(c, "exact", False) for c in curves) else None

    def decompose(self, spacing: float | None = None):
        """The medial-axis decomposition of the domain (of a NURBS surface's parameter rectangle
        when there is no domain)."""
        from topofind.geometry.decomposition import decompose

        domain = self.domain
        if domain is None and self.surface is not None and self.surface.parameter_domain() is not None:
            domain = self.surface.parameter_domain()
        if domain is None:
            raise InputError("no domain to decompose: give an example, a domain file or a NURBS surface")
        return decompose(domain, spacing=spacing, surface=self.surface)


def resolve_source(example: str | None = None, domain=None, surface=None) -> Source:
    """The `Source` of the paper's ``example``, or of a ``domain`` file (JSON, or Rhino .3dm) and a
    ``surface`` file (either may be None).

    Raises
    ------
    InputError
        An unknown example, an example given with files, or a file that does not read.
    """
    if example is not None:
        if domain is not None or surface is not None:
            raise InputError("give an example or a domain and surface, not both")
        if example not in EXAMPLES:
            raise InputError(f"example {example!r}: known examples are {', '.join(EXAMPLES)}")
        from topofind.examples.british_museum import british_museum_domain, british_museum_surface

        return Source(example, british_museum_domain(), british_museum_surface())
    srf = dom = None
    if surface is not None:
        from topofind.geometry.surfaces import load_surface

        srf = load_surface(surface)
    if domain is not None:
        if Path(domain).suffix.lower() == ".3dm":
            from topofind.geometry.rhino import read_3dm

            dom, embedded = read_3dm(domain)
            srf = srf or embedded
        else:
            from topofind.geometry.domain import load_domain

            dom = load_domain(domain)
    name = Path(domain).name if domain is not None else (Path(surface).name if surface is not None else "flat")
    return Source(name, dom, srf)


def start_topology(source: Source, *, start=None, spacing: float | None = None, renumber: str = "none",
                   where: str = "renumber"):
    """The coarse mesh every design starts from, the decomposition (None when read from
    ``start``), and a phrase saying where the mesh came from.

    ``start`` is a coarse mesh file (else the domain is decomposed); ``renumber = "topology-0"``
    relabels the mesh onto the built-in topology 0 (the paper's Table 1 keys); ``where`` prefixes
    the refusal of a mesh that is not topology 0.
    """
    from topofind.engine.examples import topology_0
    from topofind.engine.relabel import relabel_like

    dec = None
    if start:
        from topofind.formats import read_mesh

        mesh, origin = read_mesh(start), f"the coarse mesh {start}"
    else:
        dec = source.decompose(spacing)
        mesh = dec.mesh
        origin = f"the medial axis of {source.name} ({dec.samples.spacing:.2f} m sampling)"
    if renumber == "topology-0":
        try:
            mesh = relabel_like(mesh, topology_0())
        except ValueError:
            raise InputError(f"{where} = \"topology-0\": the start topology "
                             f"({mesh.number_of_vertices()}/{mesh.number_of_edges()}/{mesh.number_of_faces()} V/E/F) "
                             "is not an oriented copy of the built-in topology 0") from None
        origin += ", renumbered onto topology 0"
    return mesh, dec, origin
