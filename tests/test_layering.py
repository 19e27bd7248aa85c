"""The import graph between topofind's packages flows one way, down the data flow.

Each package may import only packages of lower layers (docs/architecture.md draws them). A new
package gets a layer here; an import against the flow fails this test, naming the file.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).parents[1]
LAYERS = {
    "errors": 0,
    "grammar": 1, "rules": 1, "executors": 1, "formats.atomic": 1,
    "engine": 2, "polygons": 2,
    "formats.readers": 3, "geometry.curves": 3,
    "geometry": 4, "dense": 4, "analysis": 4, "metrics": 4, "som": 4,
    "patterns": 5, "relaxation": 5,
    "formats": 6,  # the files of every stage; its atomic writes and JSON readers sit lower
    "formfinding": 7,
    "examples": 8,
    "api": 9, "exploration": 9,
    "search": 10, "viewer": 10,
    "cli": 11,
    "__main__": 12,
}
# The one upward edge allowed: a notebook display hook, imported when Jupyter asks for it.
DISPLAY_HOOK = "_repr_html_"


def _unit(dotted: str) -> str:
    """The most specific entry of LAYERS for a module path under topofind ("formats.atomic", "dense")."""
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in LAYERS:
            return ".".join(parts[:n])
    return parts[0]


def _package(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    if parts[0] != "topofind":
        return parts[0]  # engine/, grammar/, rules/
    return _unit(".".join(parts[1:])) if len(parts) > 1 else "__init__"


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    hooks = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and f.name == DISPLAY_HOOK
             for n in ast.walk(f)}
    for node in ast.walk(tree):
        if id(node) in hooks:
            continue
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name


def _sources():
    for folder in ("engine", "grammar", "rules", "topofind"):
        yield from sorted((ROOT / folder).rglob("*.py"))


def test_every_package_has_a_layer():
    packages = {_package(p) for p in _sources()} - {"__init__"}
    assert packages <= set(LAYERS), f"give these packages a layer in tests/test_layering.py: {packages - set(LAYERS)}"


def test_imports_go_down_the_layers():
    wrong = []
    for path in _sources():
        src = _package(path)
        if src == "__init__":  # the facade re-exports lazily, by name
            continue
        for line, module in _imports(path):
            parts = module.split(".")
            if parts[0] != "topofind" or len(parts) < 2:
                continue
            dst = _unit(".".join(parts[1:]))
            if dst == src or dst.split(".")[0] == src.split(".")[0] and dst.startswith(src + "."):
                continue
            if LAYERS.get(dst, 99) >= LAYERS[src] and not (dst.startswith(src) or src.startswith(dst)):
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {src} imports {module}")
    assert not wrong, "imports against the data flow:\n" + "\n".join(wrong)
