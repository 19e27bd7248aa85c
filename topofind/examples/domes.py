"""Dome grids: the structural benchmarks of the frame analysis (shallow dome, clamped edges).

`dome_grid` builds the node, beam and quad arrays of an ``n × n`` grid on a paraboloid;
`shallow_dome_grid` makes it the frame model of the shallow-dome benchmark that the frame tests
and benchmarks compare against PyNite and against closed-form oracles.
"""

from __future__ import annotations

import numpy as np

from topofind.analysis.frame import FrameModel
from topofind.analysis.sections import CHS, Material

__all__ = ["dome_grid", "shallow_dome_grid"]


def dome_grid(n: int, span: float = 30.0, rise: float = 3.0, span_y: float | None = None):
    """A grid of ``n × n`` bays on the paraboloid ``z = rise·(1 − (x/a)²)(1 − (y/b)²)``.

    The plan is ``span × span_y`` (default square) centred on the origin; node ``k = row·(n+1) + col``.

    Returns
    -------
    nodes : ((n+1)², 3) array
    elements : (2n(n+1), 2) int array
        Beams along x (first) then along y.
    faces : (n², 4) int array
        The quads, counter-clockwise in plan.
    boundary : ((n+1)²,) bool array
        Nodes on the plan's edge.

    Examples
    --------
    >>> nodes, elements, faces, boundary = dome_grid(4)
    >>> len(nodes), len(elements), len(faces), int(boundary.sum())
    (25, 40, 16, 16)
    """
    a = span / 2
    b = (span_y if span_y is not None else span) / 2
    X, Y = np.meshgrid(np.linspace(-a, a, n + 1), np.linspace(-b, b, n + 1))
    Z = rise * (1 - (X / a) ** 2) * (1 - (Y / b) ** 2)
    nodes = np.c_[X.ravel(), Y.ravel(), Z.ravel()]
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    elements = np.r_[np.c_[idx[:, :-1].ravel(), idx[:, 1:].ravel()], np.c_[idx[:-1, :].ravel(), idx[1:, :].ravel()]]
    faces = np.c_[idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()]
    boundary = np.zeros((n + 1, n + 1), dtype=bool)
    boundary[[0, -1], :] = True
    boundary[:, [0, -1]] = True
    return nodes, elements, faces, boundary.ravel()


def shallow_dome_grid(n: int = 30, span: float = 30.0, rise: float = 3.0, load: float = -10e3,
                      section: CHS | None = None, material: Material | None = None) -> FrameModel:
    """The shallow-dome grid benchmark (structural reference §4.1).

    A ``span × span`` plan centred on the origin with ``(n+1)²`` nodes on the paraboloid
    ``z = rise·(1 − (x/h)²)(1 − (y/h)²)``, ``h = span/2`` (`dome_grid`); beams along both grid
    directions; all boundary nodes clamped; ``load`` [N] in Z on every free node; CHS 300×10,
    E = 210 GPa, G = 80.77 GPa (ρ = 7850, fy = 355 MPa) unless given.

    Examples
    --------
    >>> m = shallow_dome_grid(30)
    >>> m.n_nodes, m.n_elements, int((~m.supports).sum())
    (961, 1860, 5046)
    >>> from topofind.analysis.frame import analyse
    >>> r = analyse(m, buckling=False)
    >>> round(float(r.displacements[480, 2]) * 1e3, 9)             # centre deflection [mm]
    -3.750985366
    """
    nodes, elements, _, boundary = dome_grid(n, span, rise)
    supports = np.repeat(boundary[:, None], 6, axis=1)
    loads = np.zeros((len(nodes), 6))
    loads[~boundary, 2] = load
    return FrameModel(nodes, elements, section or CHS(0.3, 0.01),
                      material or Material(E=210e9, G=80.77e9, rho=7850.0, fy=355e6), supports, loads)
