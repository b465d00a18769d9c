"""The report's tables as rows, and their CSV files (one header row, units in the names).

The same rows feed the HTML tables, the PDF and the CSVs, so they always agree. Missing
values (a metric a cut does not have, NaN) are empty cells.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Iterable, Sequence

from station.model.batch import METRICS, ProfileSummary
from station.reports.collect import BatchData
from station.textsafe import csv_cell


def cell(value: Any) -> Any:
    """A table cell: None/NaN become empty; floats keep 6 significant digits.

    (The CSV files also pass text through :func:`station.textsafe.csv_cell`.)
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "" if not math.isfinite(value) else float(f"{value:.6g}")
    try:
        import numpy as np

        if isinstance(value, np.floating):
            return cell(float(value))
        if isinstance(value, np.integer):
            return int(value)
    except ImportError:  # pragma: no cover
        pass
    return value


def write_csv(path: Path, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> Path:
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow([csv_cell(cell(v)) for v in r])
    return path


def _stat(p: ProfileSummary, key: str, what: str) -> float | None:
    s = next((s for s in p.stats if s.key == key), None)
    return None if s is None else getattr(s, what)


SUMMARY_HEADER = (
    "profile", "cuts", "peak_force_mean_n", "peak_force_sd_n", "peak_force_cv",
    "peak_disp_mean_mm", "rmse_rel_mean", "gain_mean", "offset_mean_n", "hysteresis_mean_nmm",
    "verdict", "deviating_cuts", "flags",
)


def summary_rows(data: BatchData) -> list[list[Any]]:
    rows = []
    for p in data.summary.profiles:
        verdict = "" if p.passed is None else ("pass" if p.passed else "fail")
        rows.append([
            p.name, p.n_cuts, _stat(p, "peak_force_n", "mean"), _stat(p, "peak_force_n", "sd"),
            _stat(p, "peak_force_n", "cv"), _stat(p, "peak_disp_mm", "mean"),
            _stat(p, "rmse_rel", "mean"), _stat(p, "gain", "mean"), _stat(p, "offset_n", "mean"),
            _stat(p, "hysteresis_nmm", "mean"), verdict,
            " ".join(d.label for d in p.deviations), len(p.flags),
        ])
    return rows


def metric_header() -> tuple[str, ...]:
    return ("profile", "cut", "run_file", "inside_band", "passed") + tuple(k for k, _, _ in METRICS)


def metric_rows(data: BatchData) -> list[list[Any]]:
    rows = []
    for p in data.summary.profiles:
        runs = data.profile_runs.get(p.name, ())
        for i, c in enumerate(p.cuts):
            f = Path(runs[i].path).name if i < len(runs) else ""
            rows.append([p.name, c.label, f, c.inside_fraction, c.passed]
                        + [c.metrics.get(k) for k, _, _ in METRICS])
    return rows


def stats_rows(data: BatchData) -> list[list[Any]]:
    return [[p.name, s.key, s.unit, sum(v is not None for v in s.values), s.mean, s.sd, s.cv]
            for p in data.summary.profiles for s in p.stats]


def curve_rows(data: BatchData) -> list[list[Any]]:
    rows = []
    for p in data.summary.profiles:
        fwd = p.estimate.forward_n if p.estimate is not None else [None] * p.grid_mm.size
        rev = p.estimate.reverse_n if p.estimate is not None else [None] * p.grid_mm.size
        for i, d in enumerate(p.grid_mm):
            rows.append([p.name, d, fwd[i], rev[i], p.press_mean_n[i], p.press_sd_n[i],
                         p.release_mean_n[i], p.release_sd_n[i]])
    return rows


def cut_curve_rows(data: BatchData) -> list[list[Any]]:
    rows = []
    for p in data.summary.profiles:
        for c in p.cuts:
            for i, d in enumerate(p.grid_mm):
                rows.append([p.name, c.label, d, c.press.force_n[i], int(c.press.count[i]),
                             c.release.force_n[i], int(c.release.count[i])])
    return rows


def extrema_rows(data: BatchData) -> list[list[Any]]:
    rows = []
    for p in data.summary.profiles:
        for c in p.cuts:
            if c.comparison is None:
                continue
            for e in c.comparison.extrema:
                rows.append([p.name, c.label, e.kind, e.est_disp_mm, e.est_force_n, e.meas_disp_mm,
                             e.meas_force_n, e.disp_err_mm, e.force_err_n, e.perceptible])
    return rows


def spring_rows(data: BatchData) -> list[list[Any]]:
    rows = []
    for fam in data.springs:
        for fit, info, run in zip(fam.fits, fam.infos, fam.runs):
            rows.append([fam.kind, fit.label, info.label if info else "", Path(run.path).name,
                         fit.k_n_per_mm, fit.r2, fit.residual_rms_n, fit.onset_mm,
                         fit.range_mm[0], fit.range_mm[1], fit.origin.k_n_per_mm, fit.origin.r2,
                         fit.fea_slope_n_per_mm, fit.factor, len(fit.strokes)])
    return rows


SPRING_HEADER = ("kind", "sample", "variant", "run_file", "k_n_per_mm", "r2", "residual_rms_n",
                 "onset_mm", "fit_from_mm", "fit_to_mm", "k_through_origin_n_per_mm",
                 "r2_through_origin", "fea_slope_n_per_mm", "factor", "strokes")


def write_all(data: BatchData, out: Path) -> list[Path]:
    """Write every CSV of the report into ``out``; returns their paths."""
    paths = [
        write_csv(out / "summary.csv", SUMMARY_HEADER, summary_rows(data)),
        write_csv(out / "metrics.csv", metric_header(), metric_rows(data)),
        write_csv(out / "metric_stats.csv",
                  ("profile", "metric", "unit", "n", "mean", "sd", "cv"), stats_rows(data)),
        write_csv(out / "curves.csv",
                  ("profile", "d_mm", "estimate_forward_n", "estimate_reverse_n", "press_mean_n",
                   "press_sd_n", "release_mean_n", "release_sd_n"), curve_rows(data)),
        write_csv(out / "cut_curves.csv",
                  ("profile", "cut", "d_mm", "press_n", "press_samples", "release_n",
                   "release_samples"), cut_curve_rows(data)),
        write_csv(out / "extrema.csv",
                  ("profile", "cut", "kind", "est_disp_mm", "est_force_n", "meas_disp_mm",
                   "meas_force_n", "disp_err_mm", "force_err_n", "perceptible"), extrema_rows(data)),
        write_csv(out / "flags.csv", ("profile", "flag"),
                  [[p.name, f] for p in data.summary.profiles for f in p.flags]),
    ]
    if data.springs:
        paths.append(write_csv(out / "springs.csv", SPRING_HEADER, spring_rows(data)))
    return paths
