"""The rewrite core: coarse quad meshes, matching, propagation, strip collapse, sequences.

Public names are re-exported here; each topic lives in its own module.
"""

if __name__ != "topofind.engine":  # this folder is mapped into the package by pyproject.toml
    raise ImportError(
        f"'engine/' is the package topofind.engine: import topofind.engine, not {__name__} "
        "(install topofind with `pip install -e .` or `make test`; see docs/architecture.md)"
    )

from .apply import ApplyResult, apply_batch, apply_rule
from .canonical import Canonical, canonical_form, certificate
from .collapse import CollapseError, collapse_strip
from .enumeration import Enumeration, enumerate_sequence
from .family import expand_family
from .isomorphism import TopologySet, canonical_hash, is_isomorphic
from .mesh import MeshError, QuadMesh
from .propagation import PropagationError, propagate
from .rewrite import CompiledRule, Match, NoMatch, compile_rule
from .strips import Strip, collect_strips, polyedge, strip_of_edge
from .symmetry import site_classes, site_orbits
from .topology import boundary_loops, index_sum, singularities, singularity_census, vertex_index
from .validity import Problem, is_valid, problems

__all__ = [
    "ApplyResult", "apply_batch", "apply_rule", "CollapseError", "collapse_strip", "TopologySet",
    "canonical_hash", "is_isomorphic", "MeshError", "QuadMesh", "PropagationError", "propagate",
    "CompiledRule", "Match", "NoMatch", "compile_rule", "Strip", "collect_strips", "polyedge",
    "strip_of_edge", "boundary_loops", "index_sum", "singularities", "singularity_census",
    "vertex_index", "Problem", "is_valid", "problems", "Canonical", "canonical_form", "certificate",
    "Enumeration", "enumerate_sequence", "expand_family", "site_classes", "site_orbits",
]
