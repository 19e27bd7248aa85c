"""The mesh's attribute keys are spelled once, in topofind.engine.attributes."""

from __future__ import annotations

import re
from pathlib import Path

from topofind.engine import attributes as keys
from topofind.engine.examples import grid

ROOT = Path(__file__).parents[2]
# keys with no other meaning in the code (``"xyz"``, ``"name"``, ``"feature"``... are also file
# format and DSL words, so only the stage-specific ones are checked by spelling)
SPELLED_ONCE = [keys.SURFACE_XYZ, keys.EDGE_POLYLINES, keys.EDGE_POLYLINES_3D, keys.FEATURE_CURVES,
                keys.DECOMPOSITION_FIXES, keys.INVERTED_FACES]
# A design's counts (its record, its quality figures, the search's scoring) name folds with the
# same word as the decomposition's attribute; only these files may spell it, and only that key.
RECORD_FIELD = {keys.INVERTED_FACES: {"topofind/geometry/quality.py", "topofind/exploration/run.py",
                                      "topofind/search/evaluate.py"}}
# topofind/exploration is being rewritten on another branch; its one read (pipeline.py, a vertex's
# surface position) moves to `position` there
NOT_YET = {"topofind/exploration/pipeline.py"}


def test_stage_keys_are_not_spelled_outside_the_attributes_module():
    pattern = re.compile("|".join(rf"[\"']{re.escape(k)}[\"']" for k in SPELLED_ONCE))
    offenders = []
    for folder in ("engine", "grammar", "topofind"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if rel == "engine/attributes.py" or rel in NOT_YET:
                continue
            for i, line in enumerate(path.read_text().splitlines(), 1):
                code = line.split("#", 1)[0]
                found = {m.group(0)[1:-1] for m in pattern.finditer(code)}
                found = {k for k in found if rel not in RECORD_FIELD.get(k, ())}
                if found and not code.lstrip().startswith((">>>", "``")) and "``" not in code:
                    offenders.append(f"{rel}:{i}: {line.strip()}")
    assert offenders == []


def test_position_prefers_the_surface_and_polylines_default_to_empty():
    m = grid(1, 1)
    assert not keys.on_surface(m)
    m.vertex[0][keys.SURFACE_XYZ] = (0.0, 0.0, 2.0)
    assert not keys.on_surface(m)  # every vertex needs one
    assert keys.position(m, 0) == (0.0, 0.0, 2.0) and keys.position(m, 0, surface=False) == (0.0, 0.0, 0.0)
    assert keys.position(m, 1) == tuple(m.xyz(1))
    m.attributes[keys.EDGE_POLYLINES] = {"0-1": [[0, 0], [1, 0]]}
    assert keys.edge_polylines(m) == {"0-1": [[0, 0], [1, 0]]} and keys.edge_polylines(m, surface=True) == {}
