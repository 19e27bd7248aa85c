"""The import graph between topofind's packages flows one way, down the data flow.

Each package may import only packages of lower layers (docs/architecture.md draws them). A new
package gets a layer here; an import against the flow fails this test, naming the file.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).parents[1]
LAYERS = {
    "errors": 0,
    "grammar": 1, "rules": 1,
    "engine": 2,
    "formats": 3,
    "geometry": 4, "dense": 4, "analysis": 4, "metrics": 4, "som": 4,
    "patterns": 5, "relaxation": 5,
    "formfinding": 6,
    "examples": 7,
    "api": 8, "exploration": 8,
    "search": 9, "viewer": 9,
    "cli": 10,
    "__main__": 11,
}


def _package(path: Path) -> str:
    parts = path.relative_to(ROOT).parts
    if parts[0] != "topofind":
        return parts[0]  # engine/, grammar/, rules/
    return parts[1].removesuffix(".py") if len(parts) > 1 else "__init__"


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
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
            if parts[0] != "topofind" or len(parts) < 2 or parts[1] == src:
                continue
            if LAYERS.get(parts[1], 99) >= LAYERS[src]:
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {src} imports {module}")
    assert not wrong, "imports against the data flow:\n" + "\n".join(wrong)
