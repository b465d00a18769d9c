"""``station estimate PROFILE [PROFILE ...]``: the built-in FD estimator from the command line.

Every PROFILE (.json or .svg) is loaded and checked first, so a bad file fails before any
output; then each is estimated in this one process. ``--format json`` prints one JSON object
per profile per line; ``csv`` one row per sample; ``plot`` a terminal plot of the press
(forward) and release (reverse) curves. ``--example NAME`` adds a built-in parametric profile; without any
profile the reference triangle bump is estimated.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys

from station.cli._mechanism_args import (
    add_mechanism_arguments,
    load_left_profile,
    mechanism_from_args,
    spring_table_from_args,
)
from station.errors import UsageError
from station.textsafe import csv_cell, printable

FORMATS = ("json", "csv", "plot")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("profiles", nargs="*", metavar="PROFILE", help="profile files (.json or .svg); none: a built-in example")
    parser.add_argument("--example", action="append", default=[], metavar="NAME",
                        help="also estimate a built-in parametric profile: " + ", ".join(_generator_names()))
    add_mechanism_arguments(parser)
    g = parser.add_argument_group("estimator")
    g.add_argument("--mode", choices=("sandbox", "exact"), default="sandbox", help="sandbox (default: as the published sandbox) or exact geometry")
    g.add_argument("--friction", type=float, default=None, metavar="MU", help="friction coefficient (default 0.2 sandbox, 0.21 exact)")
    g.add_argument("--step", type=float, default=0.2, metavar="MM", help="displacement step (default 0.2)")
    g.add_argument("--corner-radius", type=float, default=None, metavar="MM",
                   help="exact mode: fillet of the cut's corners (default 0.3, as the sandbox; 0: sharp)")
    avg = g.add_mutually_exclusive_group()
    avg.add_argument("--average", dest="average", action="store_const", const=True, default=None,
                     help="average the force ratios over neighbouring samples (sandbox default)")
    avg.add_argument("--no-average", dest="average", action="store_const", const=False,
                     help="no ratio averaging (exact default)")
    g.add_argument("--format", choices=FORMATS, default="plot", help="output format (default plot)")
    g.add_argument("--detail", action="store_true", help="json: include per-side arrays (force, friction, deflection, angle, contact)")
    g.add_argument("--width", type=int, default=None, help="plot width in columns (default: terminal)")
    g.add_argument("--height", type=int, default=22, help="plot height in rows (default 22)")


def _generator_names() -> list[str]:
    from station.model.generators import GENERATORS

    return sorted(GENERATORS)


def _generated(name: str, args: argparse.Namespace):
    from station.model.generators import GENERATORS
    from station.model.profile import profile_length_mm

    if name not in GENERATORS:
        raise UsageError(f"unknown --example {name!r}; choose from {', '.join(_generator_names())}")
    return GENERATORS[name](length_mm=profile_length_mm(args.travel))


def _example_profile(args: argparse.Namespace):
    from station.model.generators import triangle
    from station.model.profile import profile_length_mm

    length = profile_length_mm(args.travel)
    return triangle(10.0, 13.0, 1.0, length_mm=length, name="example-triangle-bump")


def run(args: argparse.Namespace) -> int:
    from station.model.estimator import estimate

    if args.step is not None and not args.step > 0:
        raise UsageError(f"--step must be positive, got {args.step:g}")
    if args.friction is not None and not 0 <= args.friction < 2:
        raise UsageError(f"--friction must be in [0, 2), got {args.friction:g}")
    table = spring_table_from_args(args)
    from dataclasses import replace

    from station.model.profile import load_sandbox_right, load_sandbox_spring

    lefts = [load_left_profile(p, args) for p in args.profiles] + [_generated(n, args) for n in args.example]
    lefts = lefts or [_example_profile(args)]
    mechs = [mechanism_from_args(args, left) for left in lefts]
    # A sandbox export carries its own right profile and base spring setting; options win.
    length = mechs[0].profile_length_mm
    for i, path in enumerate(args.profiles):
        if not args.right and not args.symmetric:
            right = load_sandbox_right(path, length_mm=length)
            if right is not None:
                mechs[i] = replace(mechs[i], right=right)
        if args.base_spring is None:
            spring = load_sandbox_spring(path)
            if spring is not None:
                mechs[i] = replace(mechs[i], base_spring=spring)
    estimates = []
    for mech in mechs:
        est = estimate(
            mech, mode=args.mode, step_mm=args.step, friction=args.friction, table=table,
            corner_radius_mm=args.corner_radius, average=args.average,
        )
        if args.format == "json":
            print(json.dumps(est.to_json_dict(sides=args.detail), separators=(",", ":")), flush=True)
        else:
            estimates.append(est)
    if args.format == "csv":
        _write_csv(estimates, sys.stdout)
        for est in estimates:
            for w in est.warnings:
                print(f"warning: {est.name}: {w}", file=sys.stderr)
    elif args.format == "plot":
        width = args.width or shutil.get_terminal_size((100, 24)).columns
        if args.height < 6 or width < 30:
            raise UsageError("the plot needs at least 30 columns and 6 rows")
        text = render_plot(estimates, width=width, height=args.height)
        if not sys.stdout.isatty():
            from station.reports.terminal import uncolorize

            text = uncolorize(text)
        print(text)
        for est in estimates:
            peak = int(est.forward_n.argmax())
            print(f"{printable(est.name)}: peak {est.forward_n[peak]:.3f} N at {est.d_mm[peak]:.1f} mm ({est.mode}, "
                  f"k_side {est.k_side_n_per_mm:.4f} N/mm, friction {est.friction:g})")
            for w in est.warnings:
                print(printable(f"  warning: {w}"))
    return 0


def _write_csv(estimates, out) -> None:
    side_names = sorted({s for est in estimates for s in est.sides})
    cols = ["name", "mode", "d_mm", "forward_n", "reverse_n", "base_n", "status"]
    for s in side_names:
        cols += [f"{s}_force_n", f"{s}_friction_n", f"{s}_deflection_mm", f"{s}_angle_deg", f"{s}_status"]
    w = csv.writer(out, lineterminator="\n")
    w.writerow(cols)
    for est in estimates:
        for i, d in enumerate(est.d_mm):
            row = [csv_cell(est.name), est.mode, f"{d:.6g}", f"{est.forward_n[i]:.9g}", f"{est.reverse_n[i]:.9g}", f"{est.base_n[i]:.9g}", est.status[i]]
            for s in side_names:
                side = est.sides.get(s)
                if side is None:
                    row += ["", "", "", "", ""]
                else:
                    row += [f"{side.force_n[i]:.9g}", f"{side.friction_n[i]:.9g}", f"{side.deflection_mm[i]:.9g}",
                            f"{side.angle_deg[i]:.9g}", side.status[i]]
            w.writerow(row)


#: colours given to the estimates in turn, two each (press, release)
_COLORS = ("red", "blue", "green", "magenta", "cyan", "yellow", "orange")


def render_plot(estimates, *, width: int, height: int) -> str:
    """Press and release curves of each estimate (a colour pair each), as terminal text.

    Drawn as points on the estimate's displacement grid by
    :func:`station.reports.terminal.render_fd`, which also drops NaN samples.
    """
    from station.reports.terminal import Series, render_fd

    series = []
    for n, est in enumerate(estimates):
        pair = (_COLORS[(2 * n) % len(_COLORS)], _COLORS[(2 * n + 1) % len(_COLORS)])
        for force_n, label, color in ((est.forward_n, "press", pair[0]), (est.reverse_n, "release", pair[1])):
            series.append(Series(est.d_mm, force_n, f"{est.name} {label}" if len(estimates) > 1 else label,
                                 color=color, lines=False))
    names = ", ".join(e.name for e in estimates[:3]) + (" ..." if len(estimates) > 3 else "")
    return render_fd(series, width, height, title=f"estimated FD curve ({estimates[0].mode}): {names}",
                     xlabel="displacement (mm)", ylabel="force (N)")
