"""``topofind frame MODEL.json [--json]``: linear static analysis and linear buckling of a frame.

Analyses the model's own nodal loads (plus the self-weight with ``--self-weight``). Prints the
largest displacement, the first buckling load factor, the steel mass and the largest utilisation
(the linear N–M interaction, or EN 1993-1-1 with member buckling, curve a, with
``--utilisation ec3``);
``--json`` prints ``{"displacements": [[ux, uy, uz, rx, ry, rz], ...], "max_displacement",
"max_displacement_node", "buckling_factor", "mass", "max_utilisation", "reactions"}`` (SI units;
``buckling_factor`` is ``null`` when the loads compress nothing). Exit 2 on bad input; 4 when the
numerics fail: a mechanism (singular stiffness), or an overflow (values too large for double precision).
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


def run(args) -> int:
    from topofind.analysis.frame import analyse
    from topofind.analysis.model_io import read_frame_model

    model = read_frame_model(args.model)
    try:  # an overflow is reported as one, not as the mechanism its infinities would look like
        with np.errstate(over="raise"):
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
