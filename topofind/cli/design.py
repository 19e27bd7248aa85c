"""``topofind design [CONFIG.toml] -o DIR``: one design through the whole pipeline.

domain (or example, or a coarse mesh) -> coarse mesh (medial axis) -> rule sequence -> dense mesh
-> relaxed on the surface -> patterns (each relaxed again) -> thrust network. Each stage writes
its file and its picture into DIR (`topofind.exploration.design`: the stages of a study's
designs). Everything is first written to a temporary folder beside DIR, which replaces DIR's files
only when every stage has succeeded: a failed design leaves nothing half-written. Without CONFIG,
the shipped British Museum configuration (the paper's Figures 3, 4 and 6) is used.
"""

from __future__ import annotations

from pathlib import Path

from topofind.errors import InputError, RuleRefused
from topofind.examples import design_file

DEFAULT_CONFIG = design_file("british-museum")


def register(sub) -> None:
    p = sub.add_parser("design", help="one design through the pipeline: coarse mesh, rules, dense mesh, patterns, relaxation, form finding")
    p.add_argument("config", nargs="?", metavar="CONFIG.toml", help="the design (default: the British Museum)")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.exploration.design import load_design_config, write_design

    config = Path(args.config) if args.config else DEFAULT_CONFIG
    design = load_design_config(config)
    from ._common import Output, guard_outputs

    guard_outputs([config, *(design.get(k) for k in ("domain", "surface", "coarse"))],
                  [Output(Path(args.output), "-o", "folder", members=r"(coarse|dense|pattern|thrust).*\.(json|png)")])
    try:
        files = write_design(design, args.output)
    except RuleRefused as exc:  # the design's input does not hold together: bad input, as every stage's
        raise InputError(f"{config}: stage 'rules' refused: {exc}") from None
    print(f"design '{design.get('name', config.stem)}' written to {args.output}/: {', '.join(files)}")
    return 0
