"""``topofind view MESH [--surface FILE | --example british-museum] [--rules-dir DIR] [--sequence SEQ] -o VIEW.html``.

One self-contained page (it works offline) to read a mesh and pick sites: the plan with every
vertex key as text, hovering a half-edge shows ``(u,v)``, the faces on both sides and its strip,
the sites of every rule of the loaded library, and clicking a site adds ``RULE@(u,v)`` to the
sequence box; singularities, poles and strips on request; a 3-D view (on the surface when one
is given). MESH may be a coarse mesh, a dense mesh or a pattern. ``--sequence`` shows its result
next to the input, new vertices marked; a sequence that does not apply still writes the page of
the input with the refusal shown, and exits 1. Bad input (a mesh that cannot be read, a rule
folder with errors, a sequence that cannot be read) exits 2 with nothing written.
"""

from __future__ import annotations

import os

from topofind.errors import InputError

from ._common import add_rules_dir_argument, load_library


def register(sub) -> None:
    p = sub.add_parser("view", help="an interactive page of a mesh: vertex keys, half-edges, rule sites (HTML)",
                       description=__doc__.split("\n\n", 1)[1])
    p.add_argument("mesh", metavar="MESH")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--surface", metavar="FILE", help="surface JSON: the 3-D view lifts the plan onto it")
    g.add_argument("--example", choices=["british-museum"], help="the Great Court roof as the surface")
    p.add_argument("--sequence", "-s", metavar="SEQ", help="show the result of this sequence next to the input")
    p.add_argument("-o", "--output", required=True, metavar="VIEW.html", help="the page to write (.html)")
    add_rules_dir_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from topofind.viewer import build_view, read_viewable, write_view

    if os.path.splitext(args.output)[1].lower() not in (".html", ".htm"):
        raise InputError(f"-o {args.output}: use an .html file")
    library = load_library(args.rules_dir, args.override)
    mesh = read_viewable(args.mesh)
    surface = None
    if args.surface:
        from topofind.geometry.surfaces import load_surface

        surface = load_surface(args.surface)
    elif args.example == "british-museum":
        from topofind.examples.british_museum import british_museum_surface

        surface = british_museum_surface()
    view = build_view(mesh, library, surface, args.sequence)
    write_view(args.output, view.scenes, f"topofind view: {os.path.basename(args.mesh)}", titles=view.titles,
               message=view.message, sequence=view.sequence)
    print(f"wrote {args.output}")
    if view.refused:
        print(f"topofind view: {view.message} (the page shows the input)")
        return 1
    return 0
