"""``topofind design [CONFIG.toml] -o DIR``: one design through the whole pipeline.

domain (or example, or a coarse mesh) -> coarse mesh (medial axis) -> rule sequence -> dense mesh
-> relaxed on the surface -> patterns (each relaxed again) -> thrust network. Each stage writes
its file and its picture into DIR; the stages run through the same code as their own commands.
Everything is first written to a temporary folder beside DIR, which replaces DIR's files only when
every stage has succeeded: a failed design leaves nothing half-written. Without CONFIG, the
shipped British Museum configuration (the paper's Figures 3, 4 and 6) is used.
"""

from __future__ import annotations

import shutil
import tempfile
import tomllib
from contextlib import redirect_stdout
from io import StringIO
from pathlib import Path

from topofind.errors import InputError
from topofind.examples import design_file

DEFAULT_CONFIG = design_file("british-museum")
KEYS = {
    "name": str, "example": str, "domain": str, "surface": str, "coarse": str, "spacing": (int, float),
    "sequence": str, "target_length": (int, float), "patterns": list, "relax_iterations": int,
    "formfind": bool,
}


def register(sub) -> None:
    p = sub.add_parser("design", help="one design through the pipeline: coarse mesh, rules, dense mesh, patterns, relaxation, form finding")
    p.add_argument("config", nargs="?", metavar="CONFIG.toml", help="the design (default: the British Museum)")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.set_defaults(func=run)


def load_config(path: Path) -> dict:
    """The ``[design]`` table of a TOML file, with its keys and types checked."""
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    extra = set(data) - {"design"}
    if extra or "design" not in data:
        raise InputError(f"{path}: expected one [design] table, found {sorted(data) or 'nothing'}")
    design = data["design"]
    for key, value in design.items():
        if key not in KEYS:
            raise InputError(f"{path}: [design] has an unknown key '{key}' (known: {', '.join(KEYS)})")
        if not isinstance(value, KEYS[key]) or (KEYS[key] is int and isinstance(value, bool)):
            raise InputError(f"{path}: [design] {key} = {value!r} has the wrong type")
    sources = [k for k in ("example", "domain", "coarse") if k in design]
    if len(sources) != 1:
        raise InputError(f"{path}: [design] needs exactly one of example, domain or coarse (found {sources or 'none'})")
    if design.get("target_length", 1) <= 0:
        raise InputError(f"{path}: [design] target_length must be positive")
    base = path.parent
    for key in ("domain", "surface", "coarse"):
        if key in design:
            design[key] = str((base / design[key]).resolve())
    return design


def _stage(label: str, argv: list[str]) -> str:
    from topofind.cli import main

    out = StringIO()
    with redirect_stdout(out):
        code = main(argv)
    if code != 0:
        raise InputError(f"stage '{label}' failed (topofind {' '.join(argv)}): see the message above")
    return out.getvalue()


def run(args) -> int:
    config = Path(args.config) if args.config else DEFAULT_CONFIG
    design = load_config(config)
    target = Path(args.output)
    from ._common import Output, guard_outputs

    guard_outputs([config, *(design.get(k) for k in ("domain", "surface", "coarse"))],
                  [Output(target, "-o", "folder", members=r"(coarse|dense|pattern|thrust).*\.(json|png)")])
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    try:
        surface = (["--example", design["example"]] if "example" in design
                   else (["--surface", design["surface"]] if "surface" in design else []))
        coarse = work / "coarse.json"
        if "coarse" in design:
            shutil.copyfile(design["coarse"], coarse)
        else:
            src = ["--example", design["example"]] if "example" in design else [design["domain"]]
            if "surface" in design:
                src += ["--surface", design["surface"]]
            if "spacing" in design:
                src += ["--spacing", str(design["spacing"])]
            _stage("decompose", ["decompose", *src, "-o", str(coarse), "--draw", str(work / "coarse.png")])
        if design.get("sequence"):
            edited = work / "coarse-edited.json"
            _stage("rules", ["apply", str(coarse), "--sequence", design["sequence"], "-o", str(edited)])
            coarse = edited
        dense = work / "dense.json"
        _stage("densify", ["densify", str(coarse), "--curved", "--target-length", str(design.get("target_length", 1.6)),
                           "-o", str(dense), "--draw", str(work / "dense.png")])
        iters = str(design.get("relax_iterations", 20))
        relaxed = work / "dense-relaxed.json"
        _stage("relax", ["relax", str(dense), *surface, "--iterations", iters, "-o", str(relaxed),
                         "--draw", str(work / "dense-relaxed.png")])
        for op in design.get("patterns", []):
            pattern = work / f"pattern-{op}.json"
            _stage(f"pattern {op}", ["pattern", str(relaxed), "--op", str(op), "-o", str(pattern),
                                     "--draw", str(work / f"pattern-{op}.png")])
            _stage(f"relax {op}", ["relax", str(pattern), *surface, "--iterations", iters,
                                   "-o", str(work / f"pattern-{op}-relaxed.json"),
                                   "--draw", str(work / f"pattern-{op}-relaxed.png")])
        if design.get("formfind", True):
            _stage("formfind", ["formfind", str(relaxed), "-o", str(work / "thrust.json"),
                                "--draw", str(work / "thrust.png")])
        target.mkdir(parents=True, exist_ok=True)
        for f in sorted(work.iterdir()):
            f.replace(target / f.name)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    files = sorted(p.name for p in target.iterdir())
    print(f"design '{design.get('name', config.stem)}' written to {target}/: {', '.join(files)}")
    return 0
