"""``station compare RUN [RUN ...]``: measured vs the built-in estimate.

Each run is compared with the estimate of its own mechanism (stored in the run), or of
``--profile FILE`` for runs without one. ``--json`` prints one JSON object: the metrics of
every run under ``runs`` and, at the top level, those of the first run (or their means over
the runs, for the numeric ones, when several are given).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from station.errors import UsageError
from station.textsafe import printable

SUMMARY_KEYS = ("rmse_n", "rmse_rel", "max_err_n", "gain", "offset_n", "peak_meas_n", "peak_est_n",
                "hysteresis_meas_nmm", "hysteresis_est_nmm", "sticking_overlap_mm")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", metavar="RUN", nargs="+", help="run file(s) (.h5)")
    parser.add_argument("--profile", metavar="FILE", help="profile (.json/.svg) to estimate, replacing the run's")
    parser.add_argument("--mode", choices=("sandbox", "exact"), default="sandbox",
                        help="estimator mode (default sandbox, the published one)")
    parser.add_argument("--spring-table", metavar="FILE", help="lab-calibrated spring table for the estimate")
    parser.add_argument("--weber", type=float, default=0.10, metavar="W",
                        help="Weber fraction of the force JND (default 0.10)")
    parser.add_argument("--jnd-floor", type=float, default=0.05, metavar="N",
                        help="smallest perceptible force difference, N (default 0.05)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _fmt_ranges(rs) -> str:
    return ", ".join(f"{a:.1f}–{b:.1f} mm" for a, b in rs) or "none"


def human(c, path: Path) -> str:
    pm, rm = c.press_metrics, c.release_metrics
    lines = [f"{c.name}  ({path.name})",
             f"  zero at {c.zero_mm:.3f} mm recorded; JND {c.jnd.weber:.0%} (floor {c.jnd.floor_n:g} N)"]
    for m in (pm, rm):
        if m is None:
            continue
        lines.append(
            f"  {m.direction:<8} RMSE {m.rmse_n:.3f} N ({m.rmse_rel:.1%} of peak), max {m.max_err_signed_n:+.3f} N "
            f"at {m.max_err_at_mm:.1f} mm, measured = {m.gain:.3f}·estimate {m.offset_n:+.3f} N, "
            f"{m.perceptible_fraction:.0%} of bins perceptibly off, coverage {m.coverage:.0%}"
            + ("" if m.preload_err_n is None else f"; preload step at rest {m.preload_err_n:+.3f} N (not in the errors)"))
    lines.append(f"  peak     measured {c.peak_meas_n:.3f} N vs estimated {c.peak_est_n:.3f} N"
                 f" ({'perceptible' if c.peak_perceptible else 'not perceptible'})")
    for e in c.extrema:
        if e.matched:
            lines.append(f"  {e.kind:<8} est {e.est_force_n:.3f} N at {e.est_disp_mm:.1f} mm -> meas "
                         f"{e.meas_force_n:.3f} N at {e.meas_disp_mm:.1f} mm (Δd {e.disp_err_mm:+.2f} mm, "
                         f"ΔF {e.force_err_n:+.3f} N{', perceptible' if e.perceptible else ''})")
        else:
            lines.append(f"  {e.kind:<8} est {e.est_force_n:.3f} N at {e.est_disp_mm:.1f} mm -> no measured match")
    h = "—" if c.hysteresis_meas_nmm is None else f"{c.hysteresis_meas_nmm:.3f}"
    lines.append(f"  hysteresis measured {h} N·mm (mean loop area per cycle), estimated {c.hysteresis_est_nmm:.3f} N·mm")
    lines.append(f"  sticking measured {_fmt_ranges(c.sticking_meas_mm)}, estimated "
                 f"{_fmt_ranges(c.sticking_est_mm)}")
    lines += [f"  warning: {w}" for w in c.warnings]
    return "\n".join(map(printable, lines))


def run(args: argparse.Namespace) -> int:
    from station.model.compare import JND
    from station.model.springs import load_table
    from station.reports.collect import compare_run, finite_or_none, load_runs

    if args.profile and not Path(args.profile).exists():
        raise UsageError(f"no such profile file: {args.profile}")
    jnd = JND(weber=args.weber, floor_n=args.jnd_floor)
    table = load_table(args.spring_table) if args.spring_table else None
    from station.cli import report_skipped

    skipped: list[str] = []
    runs = load_runs(args.run, skipped=skipped)
    results = [(r, compare_run(r, profile_path=args.profile, mode=args.mode, jnd=jnd, table=table)) for r in runs]
    if not args.json:
        for i, (r, c) in enumerate(results):
            if i:
                print()
            print(human(c, Path(r.path)))
        return report_skipped(skipped)
    per_run = [{"file": str(r.path), **c.to_dict()} for r, c in results]
    out = dict(per_run[0]) if len(per_run) == 1 else {"name": "mean of runs"}
    if len(per_run) > 1:
        for k in SUMMARY_KEYS:
            vals = [d[k] for d in per_run if d.get(k) is not None]
            out[k] = sum(vals) / len(vals) if vals else None
        out["perceptible"] = any(d["perceptible"] for d in per_run)
    out.update(mode=args.mode, n_runs=len(per_run), runs=per_run)
    print(json.dumps(finite_or_none(out)))
    return report_skipped(skipped)
