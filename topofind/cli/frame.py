"""``topofind frame MODEL.json [--json]``: linear static analysis and linear buckling of a frame.

Analyses the model's own nodal loads (plus the self-weight with ``--self-weight``). Prints the
largest displacement, the first buckling load factor, the steel mass and the largest utilisation
(the linear N–M interaction, or EN 1993-1-1 with member buckling, curve a, with
``--utilisation ec3``);
``--json`` prints ``{"displacements": [[ux, uy, uz, rx, ry, rz], ...], "max_displacement",
"max_displacement_node", "buckling_factor", "mass", "max_utilisation", "reactions"}`` (SI units;
``buckling_factor`` is ``null`` when the loads compress nothing). Exit 2 on bad input; 4 when the
numerics fail: a mechanism (singular stiffness), or an overflow (values too large for double precision).

A sized design's model (a study's ``frame-M1.json``) carries the load cases, combinations and
limits sizing used: it is checked as sizing checked it, per combination, the SLS deflection and
the ULS utilisation and buckling factor, and the design's values (the largest deflection and
utilisation, the smallest buckling factor) reproduce its ``design.json``. ``--json`` then prints
``{"deflection", "utilisation", "buckling_factor", "mass", "deflection_limit", "combinations":
{"SLS0": {"deflection"}, ..., "ULS0": {"utilisation", "buckling_factor"}, ...}}``.
"""

from __future__ import annotations

import json
import math

import numpy as np

from topofind.errors import ComputationError


def register(sub) -> None:
    p = sub.add_parser("frame", help="analyse a frame model JSON: displacements, buckling factor, mass")
    p.add_argument("model", metavar="MODEL.json")
    p.add_argument("--json", action="store_true", help="print the results as JSON (a stable contract)")
    p.add_argument("--self-weight", action="store_true", help="add the beams' self-weight to the loads")
    p.add_argument("--no-buckling", action="store_true", help="skip the linear buckling analysis")
    p.add_argument("--utilisation", choices=("linear", "ec3"), default="linear",
                   help="member check: linear N-M interaction (default) or EC3 with member buckling (curve a)")
    p.set_defaults(func=run)


def _finite(x):
    return float(x) if x is not None and math.isfinite(x) else None


def design_check(model, checks) -> dict:
    """The design check of a sized model, as ``--json`` prints it."""
    from topofind.analysis.model_io import evaluate_design_checks

    ev = evaluate_design_checks(model, checks)
    per = ev.per_combination
    combos = {}
    for name in checks.cases.combination_names:
        if name.startswith("SLS"):
            combos[name] = {"deflection": per[name]}
        else:
            combos[name] = {"utilisation": per[f"{name} utilisation"],
                            "buckling_factor": _finite(per.get(f"{name} buckling"))}
    return {"deflection": ev.deflection, "utilisation": ev.utilisation, "buckling_factor": _finite(ev.buckling_factor),
            "mass": ev.mass, "deflection_limit": checks.deflection_limit, "combinations": combos}


def _print_check(path, model, out) -> None:
    print(f"{path}: {model.n_nodes} nodes, {model.n_elements} beams, "
          f"CHS {model.section.D * 1e3:g}x{model.section.t * 1e3:g} mm, mass {out['mass']:.6g} kg")
    for name, c in out["combinations"].items():
        if "deflection" in c:
            print(f"  {name}: deflection {c['deflection'] * 1e3:.6g} mm")
        else:
            bf = c["buckling_factor"]
            print(f"  {name}: utilisation {c['utilisation']:.6g}, buckling factor "
                  + ("none (nothing compressed)" if bf is None else f"{bf:.6g}"))
    bf = out["buckling_factor"]
    print(f"design: deflection {out['deflection'] * 1e3:.6g} mm (limit {out['deflection_limit'] * 1e3:g} mm), "
          f"utilisation {out['utilisation']:.6g}, buckling factor " + ("none" if bf is None else f"{bf:.6g}"))


def run(args) -> int:
    from topofind.analysis.frame import analyse
    from topofind.analysis.model_io import read_frame_file

    model, checks = read_frame_file(args.model)
    try:  # an overflow is reported as one, not as the mechanism its infinities would look like
        with np.errstate(over="raise"):
            if checks is not None and not (args.self_weight or args.no_buckling or args.utilisation != "linear"):
                out = design_check(model, checks)
                if args.json:
                    print(json.dumps(out, separators=(",", ":")))
                else:
                    _print_check(args.model, model, out)
                return 0
            res = analyse(model, self_weight=args.self_weight, buckling=not args.no_buckling,
                          utilisation=args.utilisation)
    except (OverflowError, FloatingPointError) as exc:
        raise ComputationError(f"{args.model}: numerical overflow ({exc}): the model's values are too large "
                               "for double precision; check its units") from None
    out = res.to_dict()
    if args.no_buckling:
        out.pop("buckling_factor")
    if args.json:
        print(json.dumps(out, separators=(",", ":")))
        return 0
    print(f"{args.model}: {model.n_nodes} nodes, {model.n_elements} beams, "
          f"CHS {model.section.D * 1e3:g}x{model.section.t * 1e3:g} mm")
    print(f"max displacement {out['max_displacement'] * 1e3:.6g} mm at node {out['max_displacement_node']}")
    if not args.no_buckling:
        bf = res.buckling_factor
        print("buckling factor " + ("none (nothing compressed)" if not math.isfinite(bf) else f"{bf:.6g}"))
    print(f"max utilisation {out['max_utilisation']:.4g}" + (" (EC3)" if args.utilisation == "ec3" else ""))
    print(f"mass {out['mass']:.6g} kg")
    return 0
