"""``station fit RUN [RUN ...]``: spring coefficients and simulation-to-physical factors.

Each run is one spring sample; press and release are fitted apart and pooled with equal weight
(see :func:`station.model.fit.fit_spring`). A mechanism run is refused unless ``--kind`` says
which spring to read it as. The correction factor uses, in order: ``--fea FILE`` (an FEA
displacement vs reaction-force CSV), ``--fea-slope K``, or the FEA slope of the spring variant
named in the run (paper tables). ``--table-out FILE`` writes a lab-calibrated spring table.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from station.errors import UsageError
from station.textsafe import printable


def _range(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in text.replace(",", ":").split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected FROM:TO in mm, e.g. 0.5:3.5, not {text!r}") from None
    if not lo < hi:
        raise argparse.ArgumentTypeError(f"the fit range must go from low to high, not {text!r}")
    return lo, hi


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", metavar="RUN", nargs="+", help="spring run file(s) (.h5), one per sample")
    parser.add_argument("--kind", choices=("side", "base"),
                        help="spring family (default: from the run; needed to fit a mechanism run as a spring)")
    fea = parser.add_mutually_exclusive_group()
    fea.add_argument("--fea-slope", type=float, metavar="K", help="FEA slope, N/mm")
    fea.add_argument("--fea", metavar="FILE", help="FEA CSV: displacement vs reaction force (Fusion 360 export)")
    fea.add_argument("--no-fea", action="store_true", help="no correction factor (do not use the table slope)")
    parser.add_argument("--range", type=_range, metavar="FROM:TO", dest="fit_range",
                        help="manual fit range of recorded displacement, mm (default: automatic)")
    parser.add_argument("--direction", choices=("both", "press", "release"), default="both",
                        help="samples to fit (default both: loading and unloading)")
    parser.add_argument("--zero", choices=("onset", "recorded"), default="onset",
                        help="deflection zero: the fitted onset (default) or the recorded zero (the paper's fit)")
    parser.add_argument("--thickness", type=float, metavar="MM", help="spring thickness T, for runs that do not name it")
    parser.add_argument("--width", type=float, metavar="MM", help="base spring width W, for runs that do not name it")
    parser.add_argument("--table-out", metavar="FILE", help="write a lab-calibrated spring table (JSON)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _override_spec(run, args):
    """The run with --thickness/--width merged into its spring metadata."""
    if args.thickness is None and args.width is None:
        return run
    from dataclasses import replace

    spec = dict(run.spring or {})
    if args.thickness is not None:
        spec["thickness_mm"] = args.thickness
    if args.width is not None:
        spec["width_mm"] = args.width
    spec.pop("fea_slope_n_per_mm", None)
    return replace(run, spring=spec)


def run(args: argparse.Namespace) -> int:
    from station.model.fit import load_fea_csv, summarize_factors
    from station.reports.collect import finite_or_none, fit_run, load_runs

    if args.fea_slope is not None and not args.fea_slope > 0:
        raise UsageError(f"--fea-slope must be positive (N/mm), got {args.fea_slope:g}")
    for name in ("thickness", "width"):
        v = getattr(args, name)
        if v is not None and not v > 0:
            raise UsageError(f"--{name} must be positive, got {v:g}")
    fea = load_fea_csv(args.fea) if args.fea else None
    from station.cli import report_skipped

    skipped: list[str] = []
    runs = [_override_spec(r, args) for r in load_runs(args.run, skipped=skipped)]
    fits, infos = [], []
    for r in runs:
        fit, info = fit_run(r, kind=args.kind, fea=fea, fea_slope_n_per_mm=args.fea_slope,
                            fit_range_mm=args.fit_range, which=args.direction, zero=args.zero,
                            use_table=not args.no_fea)
        fits.append(fit)
        infos.append(info)
    kinds = {i.kind for i in infos if i is not None}
    kind = args.kind or (kinds.pop() if len(kinds) == 1 else "spring")
    summary = summarize_factors(kind, fits)

    table_path = None
    if args.table_out:
        table_path = _write_table(Path(args.table_out), kind, fits, infos)

    per_run = []
    for r, f, i in zip(runs, fits, infos):
        d = {"file": str(r.path), **f.to_dict()}
        d["kind"] = i.kind if i else args.kind
        d["variant"] = i.variant if i else None
        d["variant_assumed"] = bool(i.assumed) if i else None
        per_run.append(d)
    out = {
        "kind": kind,
        "n_runs": len(fits),
        "k_n_per_mm": summary.k_mean_n_per_mm,
        "r2": min(f.r2 for f in fits),
        "factor": summary.factor_mean,
        "summary": summary.to_dict(),
        "runs": per_run,
        "table": None if table_path is None else str(table_path),
    }
    if args.json:
        print(json.dumps(finite_or_none(out)))
        return report_skipped(skipped)
    print(f"{'sample':<24} {'variant':<16} {'k (N/mm)':>9} {'R²':>8} {'RMS (N)':>8} {'onset':>7} "
          f"{'range (mm)':>13} {'FEA':>7} {'factor':>7}")
    for f, i in zip(fits, infos):
        fac = "—" if f.factor is None else f"{f.factor:.4f}"
        fea_s = "—" if f.fea_slope_n_per_mm is None else f"{f.fea_slope_n_per_mm:.4f}"
        rng = f"{f.range_mm[0]:.2f}–{f.range_mm[1]:.2f}"
        print(f"{printable(f.label)[:24]:<24} {printable((i.variant + ('*' if i.assumed else '')) if i else '—')[:16]:<16} {f.k_n_per_mm:>9.4f} {f.r2:>8.5f} "
              f"{f.residual_rms_n:>8.4f} {f.onset_mm:>7.3f} {rng:>13} {fea_s:>7} {fac:>7}")
        print(f"{'':<24}   k {f.k_n_per_mm:.4f} ± {f.k_se_n_per_mm:.4f} N/mm (standard error)"
              + "".join(f"; {d.direction} {d.k_n_per_mm:.4f} ± {d.k_se_n_per_mm:.4f}" for d in f.directions))
        if f.strokes:
            print(f"{'':<24}   per stroke: k " + ", ".join(f"{x.k_n_per_mm:.4f}" for x in f.strokes) + " N/mm")
    s = summary
    line = f"{kind} springs, {s.n_samples} sample(s): k = {s.k_mean_n_per_mm:.4f} N/mm (SD {s.k_sd_n_per_mm:.4f})"
    if s.factor_mean is not None:
        line += f"; factor {s.factor_mean:.3f} (SD {s.factor_sd:.3f})"
        if s.paper_factor is not None:
            line += f" vs the paper's {s.paper_factor:.2f} (SD {s.paper_sd:.3f})"
    print(line)
    if any(i is not None and i.assumed for i in infos):
        print("* the run does not name its spring; the station's default was assumed "
              "for the FEA slope (give --thickness/--width or --fea-slope)")
    if table_path:
        print(f"lab spring table written: {table_path}")
    return report_skipped(skipped)


def _write_table(path: Path, kind: str, fits, infos) -> Path:
    from station.model import springs

    groups: dict = {}
    for f, i in zip(fits, infos):
        if i is None or f.factor is None or f.fea_slope_n_per_mm is None:
            raise UsageError("--table-out needs the FEA slope of every sample (the spring variant in "
                             "the run, --thickness/--width, or --fea-slope)")
        if i.assumed:
            raise UsageError(f"{f.label}: the run does not name its spring variant; give --thickness"
                             + (" and --width" if i.kind == "base" else "") + " to write a table")
        spec = i.spec
        try:
            key = (float(spec["thickness_mm"]) if i.kind == "side"
                   else (float(spec["width_mm"]), float(spec["thickness_mm"])))
        except KeyError:
            raise UsageError(f"{f.label}: the run does not name its spring variant; give --thickness"
                             + (" and --width" if i.kind == "base" else "")) from None
        groups.setdefault((i.kind, key), []).append(f)
    side, base = {}, {}
    for (k, key), fs in groups.items():
        entry = springs.SpringEntry(
            fea_slope_n_per_mm=fs[0].fea_slope_n_per_mm,
            factor=sum(x.factor for x in fs) / len(fs),
            adjusted_n_per_mm=sum(x.k_n_per_mm for x in fs) / len(fs),
            n_samples=len(fs),
        )
        (side if k == "side" else base)[key] = entry
    table = springs.new_lab_table(side=side, base=base, notes=f"station fit of {len(fits)} {kind} sample(s)")
    return springs.save_table(table, path)
