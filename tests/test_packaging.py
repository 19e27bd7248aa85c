"""The repository layout is the import layout: one package, `topofind`, and one copy of each class."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
MAPPED = {"topofind.engine": "engine", "topofind.grammar": "grammar", "topofind.rules": "rules"}


def test_pyproject_lists_every_package_folder():
    tool = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert tool["package-dir"] == MAPPED
    on_disk = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "topofind").rglob("__init__.py")}
    on_disk |= set(MAPPED)
    assert set(tool["packages"]) == on_disk


@pytest.mark.parametrize("folder", sorted(MAPPED.values()))
def test_a_mapped_folder_cannot_be_imported_under_its_bare_name(folder):
    proc = subprocess.run([sys.executable, "-c", f"import {folder}"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0
    assert f"import topofind.{folder}, not {folder}" in proc.stderr


def test_one_copy_of_each_class():
    import topofind.engine.mesh as mesh
    from topofind import examples

    assert type(examples.topology_0()) is mesh.QuadMesh
    assert not {name.split(".")[0] for name in sys.modules} & set(MAPPED.values())
