"""Structural evaluation of frames (``topofind.analysis``).

Linear-elastic Euler–Bernoulli 3D frames of circular hollow sections, solved with numpy and
scipy.sparse: assembly (`frame`), sections and S355 (`sections`), loads and the paper's load cases
(`loads`), linear buckling (`buckling`), diameter sizing (`sizing`) and the frame model JSON
(`model_io`).

Examples
--------
>>> from topofind.analysis import FrameModel, CHS, S355, analyse
>>> m = FrameModel([[0, 0, 0], [4, 0, 0]], [[0, 1]], CHS(0.2, 0.01), S355,
...                supports=[[0, 1, 1, 1, 1, 1, 1]], loads=[[1, 0, 0, -1e4, 0, 0, 0]])
>>> round(float(analyse(m).displacements[1, 2]) * 1e3, 3)        # tip deflection [mm]
-37.611
"""

from .frame import FrameModel, FrameResult, FrameSystem, MechanismError, analyse
from .sections import CHS, S355, Material

__all__ = ["CHS", "S355", "Material", "FrameModel", "FrameResult", "FrameSystem", "MechanismError", "analyse"]
