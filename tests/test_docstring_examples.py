"""Every ``>>>`` example in topofind's docstrings runs, and gives what it shows.

The modules are imported under their package names (``topofind.engine.mesh``, never a bare
``engine.mesh``), which pytest's own ``--doctest-modules`` cannot do for the folders that
pyproject.toml maps into the package. One test per module, so a failure names it.
"""

import doctest
import importlib
import pkgutil

import pytest

import topofind
import topofind.engine
import topofind.grammar
import topofind.rules

OPTIONAL = {"topofind.geometry.rhino": "rhino3dm"}  # modules whose examples need an extra


def _modules():
    # The mapped folders are not under topofind/ on disk, so they are walked as packages of their own.
    names = set()
    for package in (topofind, topofind.engine, topofind.grammar, topofind.rules):
        names.add(package.__name__)
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if not info.name.endswith("__main__"):  # runs the command line on import
                names.add(info.name)
    return sorted(names)


@pytest.mark.parametrize("name", _modules())
def test_examples(name):
    if name in OPTIONAL:
        pytest.importorskip(OPTIONAL[name])
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(module, name) if t.examples]
    for test in tests:
        report: list[str] = []
        result = runner.run(test, out=report.append)
        assert result.failed == 0, f"{test.name} ({test.filename}:{test.lineno}):\n" + "".join(report)


def test_every_package_is_walked():
    assert {"topofind.engine.mesh", "topofind.grammar.parser", "topofind.cli", "topofind.exploration.run"} <= set(_modules())
