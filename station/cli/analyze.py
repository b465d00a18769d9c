"""``station analyze RUN``: key points of a run (peak, actuation, release, hysteresis).

Hysteresis is the mean loop area ∮F dx of the run's complete cycles
(:mod:`station.model.hysteresis`), the same number as in ``compare`` and the report.

Works on any run, including runs imported from other rigs without a profile or mechanism.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from station.errors import UsageError
from station.textsafe import printable


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", metavar="RUN", nargs="+", help="run file(s) (.h5)")
    parser.add_argument("--at", metavar="MM", type=float, action="append", default=[],
                        help="also report the mean press force at this displacement (mm from rest); repeatable")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object (several runs: {\"runs\": [...]})")


def result_dict(run, kp, at_mm: list[float]) -> dict:
    from station.reports.collect import finite_or_none, run_label

    out = {"file": str(run.path), "sample": run.meta.get("sample"), "cut": run.meta.get("cut"),
           "label": run_label(run), "source": run.meta.get("source"), **kp.to_dict()}
    if at_mm:
        out["force_at"] = [{"disp_mm": d, "force_n": kp.force_at(d)} for d in at_mm]
    return finite_or_none(out)


def _pt(p: dict | None) -> str:
    return "—" if p is None else f"{p['force_n']:.3f} N at {p['disp_mm']:.2f} mm"


def human(d: dict) -> str:
    rng = lambda r: "—" if r is None else f"samples {r[0]}–{r[1]}"  # noqa: E731
    lines = [
        f"{d['label']}  ({Path(d['file']).name})",
        f"  samples         {d['n_samples']}  (press {d['n_press']}, release {d['n_release']})",
        f"  press           {rng(d['press'])}",
        f"  release         {rng(d['release'])}",
        f"  peak force      {d['peak_force_n']:.3f} N at {d['peak_disp_mm']:.2f} mm",
        f"  tactile peak    {_pt(d['tactile_peak'])}",
        "  force drop      " + ("—" if d["drop_n"] is None else f"{d['drop_n']:.3f} N"
                                 + ("" if d["snap_ratio"] is None else f" (snap ratio {100 * d['snap_ratio']:.0f} %)")),
        f"  bottom-out      {_pt(d['bottom_out'])}",
        f"  travel          {d['travel_mm']:.2f} mm",
        f"  hysteresis      " + ("— (no complete press/release cycle)" if d["hysteresis_nmm"] is None else
                                 f"{d['hysteresis_nmm']:.3f} N·mm (mean loop area of "
                                 f"{len(d['hysteresis_cycles_nmm'])} complete cycle(s))"),
    ]
    if d["has_contact_channel"]:
        lines += [f"  actuation       {_pt(d['actuation'])}",
                  f"  release point   {_pt(d['release_point'])}"]
    else:
        lines.append("  contact         no contact channel in this run")
    for fa in d.get("force_at", []):
        f = "—" if fa["force_n"] is None else f"{fa['force_n']:.3f} N"
        lines.append(f"  force at {fa['disp_mm']:g} mm  {f}")
    return "\n".join(map(printable, lines))


def run(args: argparse.Namespace) -> int:
    from station.reports.collect import analyze_run, load_runs

    for d in args.at:
        if not d >= 0:
            raise UsageError(f"--at must be a displacement >= 0 mm, got {d:g}")
    from station.cli import report_skipped

    skipped: list[str] = []
    runs = load_runs(args.run, skipped=skipped)
    results = [result_dict(r, analyze_run(r), args.at) for r in runs]
    if args.json:
        print(json.dumps(results[0] if len(results) == 1 else {"n_runs": len(results), "runs": results}))
    else:
        print("\n\n".join(human(d) for d in results))
    return report_skipped(skipped)
