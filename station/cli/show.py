"""``station show RUN``: a run's metadata and its FD curve (plotext, in the terminal)."""

from __future__ import annotations

import argparse
import json
import shutil
import sys

from station.errors import UsageError
from station.textsafe import printable

_HEADLINE = ("sample", "cut", "batch", "operator", "rig", "source", "status", "status_reason",
             "start_time", "end_time", "n_samples", "cycles", "station_version", "note")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", help="run file (.h5)")
    parser.add_argument("--no-plot", action="store_true", help="metadata only")
    parser.add_argument("--json", action="store_true", help="metadata as one JSON object")
    parser.add_argument("--width", type=int, default=None, help="plot width in characters")
    parser.add_argument("--height", type=int, default=20, help="plot height in lines")


def run(args: argparse.Namespace) -> int:
    from station.storage.provenance import firmware_label, rig_label
    from station.storage.reader import load_run

    if args.height < 5:
        raise UsageError("--height must be at least 5")
    if args.width is not None and args.width < 30:
        raise UsageError("--width must be at least 30")
    run_ = load_run(args.run)
    meta = run_.meta
    if args.json:
        print(json.dumps({k: v for k, v in meta.items()}, default=str))
        return 0
    for key in _HEADLINE:
        value = meta.get(key)
        if value not in (None, ""):
            print(f"{key:16} {printable(value)}")
    if meta.get("flagged"):
        print(f"{'flagged':16} yes")
    wire = meta.get("wire", {})
    print(f"{'wire':16} " + printable(", ".join(f"{k} {v}" for k, v in wire.items())))
    print(f"{'recorded on':16} {printable(rig_label(meta))}")
    if meta.get("firmware"):
        print(f"{'firmware':16} {printable(firmware_label(meta['firmware']))}")
    cal = meta.get("calibration") or {}
    if cal:
        f, d = cal.get("force", {}), cal.get("displacement", {})
        print(f"{'force cal':16} " + printable(
            f"{f.get('sensor')}: {f.get('slope_n_per_v')} N/V + {f.get('intercept_n')} N "
            f"({f.get('method')}, {f.get('date')}), tare {cal.get('tare_n', 0):.4g} N"))
        print(f"{'displacement cal':16} " + printable(
            f"{d.get('sensor')}: {d.get('slope_mm')} mm x ratio + {d.get('offset_mm')} mm "
            f"({d.get('method')}, {d.get('date')})"))
    if run_.spring:
        print(f"{'spring':16} " + printable(", ".join(f"{k}={v}" for k, v in run_.spring.items())))
    if run_.mechanism is not None:
        m = run_.mechanism
        print(f"{'mechanism':16} " + printable(
            f"{m.label} ({m.sides}, base spring {'on' if m.base_spring else 'off'}, "
            f"side T {m.side_thickness_mm} mm, travel {m.travel_mm} mm)"))
    if len(run_.events):
        for ev in run_.events.itertuples():
            print(f"{'event':16} {printable(ev.kind)}: {printable(ev.detail)}")
    if args.no_plot:
        return 0
    data = run_.data
    if not len(data):
        print("(no samples)")
        return 0
    width = args.width or shutil.get_terminal_size((100, 24)).columns
    text = render_plot(data, width=width, height=args.height,
                       title=f"{printable(meta.get('sample'))} cut {meta.get('cut')} ({meta.get('status')})")
    if not sys.stdout.isatty():
        from station.reports.terminal import uncolorize

        text = uncolorize(text)
    print(text)
    return 0


#: how ``station show`` draws each stroke direction: (direction, legend label, colour)
_DIRECTIONS = ((1, "press", "red"), (-1, "release", "blue"), (0, "rest", "gray"))


def render_plot(data, *, width: int, height: int, title: str = "") -> str:
    """The FD curve as terminal text: press red, release blue, rest grey, as points.

    ``data`` is a run's sample table (``disp_mm``, ``force_n``, ``direction``); the drawing,
    thinning and NaN handling are :func:`station.reports.terminal.render_fd`'s.
    """
    from station.reports.terminal import Series, render_fd

    series = []
    for direction, label, color in _DIRECTIONS:
        part = data[data["direction"] == direction]
        if len(part):
            series.append(Series(part["disp_mm"].to_numpy(float), part["force_n"].to_numpy(float),
                                 label, color=color, lines=False))
    return render_fd(series, max(width, 30), height, title=title,
                     xlabel="displacement (mm)", ylabel="force (N)")
