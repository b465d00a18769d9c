"""Batches: the cuts of each profile against each other and against the estimate.

For each profile the cuts' press and release curves are resampled onto one grid (the
estimator's, or 0..shortest travel when there is no estimate); the batch gives the mean curve
with its SD band, the mean / SD / CV of every metric across cuts, the cuts that deviate from
their siblings (with what to do about it) and, when limits are set, a pass/fail verdict against a
tolerance band around the estimate or a golden curve. Rules are in ``docs/analysis.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from station.errors import AnalysisError
from station.model.compare import JND, Comparison, compare_samples, rest_bins
from station.model.curves import BinnedCurve, bin_curve, direction_masks, rest_zero_mm
from station.model.keypoints import KeyPoints, key_points

#: A cut deviates when its distance to its siblings' mean exceeds this many times their spread
DEVIATION_SPREAD_FACTOR = 3.0
#: ... and it differs perceptibly (JND) from their mean over at least this share of the curve
#: (differences nobody can feel are not worth a re-cut).
DEVIATION_MIN_PERCEPTIBLE = 0.10

#: Metrics summarised across cuts, in report order: (key, label, unit).
METRICS: tuple[tuple[str, str, str], ...] = (
    ("peak_force_n", "Peak force", "N"),
    ("peak_disp_mm", "Peak position", "mm"),
    ("tactile_force_n", "Tactile peak", "N"),
    ("drop_n", "Force drop", "N"),
    ("hysteresis_nmm", "Hysteresis", "N·mm"),
    ("rmse_n", "RMSE vs estimate", "N"),
    ("rmse_rel", "RMSE / peak", ""),
    ("max_err_n", "Max error", "N"),
    ("preload_err_n", "Preload step at rest", "N"),
    ("gain", "Gain a", ""),
    ("offset_n", "Offset b", "N"),
    ("peak_err_n", "Peak error", "N"),
    ("extrema_disp_err_mm", "Mean |extremum shift|", "mm"),
    ("actuation_mm", "Actuation", "mm"),
    ("release_point_mm", "Release point", "mm"),
)


@dataclass(frozen=True)
class CutData:
    """The samples of one cut (one run): raw displacement (mm), force (N), labels."""

    label: str
    disp_mm: np.ndarray
    force_n: np.ndarray
    direction: np.ndarray | None = None
    contact: np.ndarray | None = None
    cut: int | None = None


@dataclass(frozen=True)
class Limits:
    """Pass/fail limits of a profile: a band ±max(tolerance_rel·|F_ref|, tolerance_n)."""

    tolerance_rel: float = 0.15
    tolerance_n: float = 0.05
    reference: str = "estimate"
    """"estimate" (the forward curve) or "golden" (``golden_d_mm``/``golden_force_n``)."""
    min_inside: float = 0.95
    """Fraction of a cut's press bins that must lie inside the band."""
    golden_d_mm: tuple[float, ...] = ()
    golden_force_n: tuple[float, ...] = ()
    golden_run: str | None = None
    """A golden run file whose mean press curve becomes the golden curve (resolved by the
    caller that can read runs, :func:`station.reports.collect.resolve_limits`)."""
    source: str = "limits file"
    """Where the limits come from, for the report: "default (JND band)" or the file's name."""

    def __post_init__(self) -> None:
        if self.reference not in ("estimate", "golden"):
            raise AnalysisError(f"limits: reference must be 'estimate' or 'golden', not {self.reference!r}")
        if self.tolerance_rel < 0 or self.tolerance_n < 0 or not 0 < self.min_inside <= 1:
            raise AnalysisError("limits: tolerances must be >= 0 and min_inside in (0, 1]")
        if self.reference == "golden" and len(self.golden_d_mm) < 2 and self.golden_run is None:
            raise AnalysisError("limits: a golden reference needs a golden curve (>= 2 points)")

    def band(self, d_mm: np.ndarray, estimate_n: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Reference force and half-width of the band on the grid, N."""
        if self.reference == "golden":
            if len(self.golden_d_mm) < 2:
                raise AnalysisError(f"limits: the golden run {self.golden_run} was not read")
            ref = np.interp(d_mm, self.golden_d_mm, self.golden_force_n, left=np.nan, right=np.nan)
        elif estimate_n is None:
            raise AnalysisError("limits: the reference is the estimate, but the profile has none")
        else:
            ref = np.asarray(estimate_n, dtype=float)
        return ref, np.maximum(self.tolerance_rel * np.abs(ref), self.tolerance_n)


#: Share of a cut's press curve that must lie inside the default band (the JND band).
DEFAULT_MIN_INSIDE = 0.90


def default_limits(jnd: JND | None = None) -> Limits:
    """The verdict when no limits file is given: a cut passes when at least 90 % of its press
    curve (past the rest position) differs from the estimate's forward curve by no more than a
    hand can feel, the JND max(weber·|F|, floor) (10 %, 0.05 N by default)."""
    jnd = jnd or JND()
    return Limits(tolerance_rel=jnd.weber, tolerance_n=jnd.floor_n, reference="estimate",
                  min_inside=DEFAULT_MIN_INSIDE, source="default (JND band around the estimate)")


def limits_for(name: str, limits: Mapping[str, Limits] | None, jnd: JND | None = None) -> Limits:
    """The limits that judge profile ``name``: its own entry of a limits file, else the file's
    default (``"*"``), else :func:`default_limits`."""
    limits = limits or {}
    return limits.get(name) or limits.get("*") or default_limits(jnd)


@dataclass(frozen=True)
class CutResult:
    """One cut analysed: key points, the comparison (when estimated) and flat metrics."""

    label: str
    cut: int | None
    keypoints: KeyPoints
    comparison: Comparison | None
    press: BinnedCurve
    release: BinnedCurve
    metrics: Mapping[str, float | None]
    inside_fraction: float | None = None
    passed: bool | None = None


@dataclass(frozen=True)
class MetricStats:
    key: str
    label: str
    unit: str
    values: tuple[float | None, ...]
    mean: float | None
    sd: float | None
    cv: float | None
    """SD over |mean|; None with fewer than two values or when |mean| <= SD (near zero)."""

    def to_dict(self) -> dict:
        return {"key": self.key, "label": self.label, "unit": self.unit,
                "values": list(self.values), "mean": self.mean, "sd": self.sd, "cv": self.cv}


@dataclass(frozen=True)
class Deviation:
    """A cut that stands out from its siblings."""

    label: str
    distance_rel: float
    """RMS distance of its press curve to the mean of the others, over the mean curve's peak."""
    spread_rel: float
    """RMS spread of the other cuts about their own mean, same scale."""
    worst_metric: str | None
    message: str


@dataclass(frozen=True)
class ProfileSummary:
    name: str
    grid_mm: np.ndarray
    press_mean_n: np.ndarray
    press_sd_n: np.ndarray
    release_mean_n: np.ndarray
    release_sd_n: np.ndarray
    cuts: tuple[CutResult, ...]
    stats: tuple[MetricStats, ...]
    deviations: tuple[Deviation, ...]
    estimate: Any | None
    limits: Limits | None = None
    passed: bool | None = None
    flags: tuple[str, ...] = field(default=())

    @property
    def n_cuts(self) -> int:
        return len(self.cuts)


@dataclass(frozen=True)
class BatchSummary:
    name: str
    profiles: tuple[ProfileSummary, ...]

    @property
    def n_cuts(self) -> int:
        return sum(p.n_cuts for p in self.profiles)

    @property
    def flags(self) -> tuple[str, ...]:
        return tuple(f"{p.name}: {f}" for p in self.profiles for f in p.flags)


# --------------------------------------------------------------------------------------------


def _stats(values: Sequence[float | None]) -> tuple[float | None, float | None, float | None]:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return None, None, None
    mean = float(v.mean())
    sd = float(v.std(ddof=1)) if v.size > 1 else None
    # A CV of a value near zero (a mean error, say) is noise over noise: none where the mean is
    # within one SD of zero; the SD says what there is to say.
    cv = sd / abs(mean) if sd is not None and abs(mean) > sd else None
    return mean, sd, cv


def _cut_metrics(kp: KeyPoints, cmp: Comparison | None) -> dict[str, float | None]:
    m: dict[str, float | None] = {
        "peak_force_n": kp.peak.force_n,
        "peak_disp_mm": kp.peak.disp_mm,
        "tactile_force_n": kp.tactile_peak.force_n if kp.tactile_peak else None,
        "drop_n": kp.drop_n,
        "hysteresis_nmm": kp.hysteresis_nmm,
        "actuation_mm": kp.actuation.disp_mm if kp.actuation else None,
        "release_point_mm": kp.release_point.disp_mm if kp.release_point else None,
    }
    if cmp is not None:
        pm = cmp.press_metrics
        shifts = [abs(e.disp_err_mm) for e in cmp.extrema if e.disp_err_mm is not None]
        m.update(
            rmse_n=pm.rmse_n, rmse_rel=pm.rmse_rel, max_err_n=pm.max_err_n,
            preload_err_n=pm.preload_err_n, gain=pm.gain,
            offset_n=pm.offset_n, peak_err_n=cmp.peak_meas_n - cmp.peak_est_n,
            extrema_disp_err_mm=float(np.mean(shifts)) if shifts else None,
        )
    return m


def _nanmean_sd(stack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = np.sum(np.isfinite(stack), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, np.nansum(stack, axis=0) / np.maximum(n, 1), np.nan)
        dev = np.where(np.isfinite(stack), stack - mean, 0.0)
        sd = np.where(n > 1, np.sqrt(np.sum(dev * dev, axis=0) / np.maximum(n - 1, 1)), np.nan)
    return mean, sd


def _rms(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a * a))) if a.size else float("nan")


def find_deviations(labels: Sequence[str], curves: np.ndarray, metrics: Sequence[Mapping],
                    *, factor: float = DEVIATION_SPREAD_FACTOR, jnd: JND | None = None,
                    min_perceptible: float = DEVIATION_MIN_PERCEPTIBLE) -> tuple[Deviation, ...]:
    """Leave-one-out test of each cut's press curve (rows of ``curves``) against its siblings.

    Cut i deviates when D_i = RMS(c_i − mean of the others) exceeds ``factor`` × S_i, the RMS
    spread of the others about their mean, and c_i differs from that mean by more than the
    ``jnd`` in at least ``min_perceptible`` of the bins both have. With fewer than three cuts
    nothing is flagged (no majority to compare with).
    """
    jnd = jnd or JND()
    n = curves.shape[0]
    if n < 3:
        return ()
    peak = float(np.nanmax(np.abs(_nanmean_sd(curves)[0]))) or 1.0
    out = []
    for i in range(n):
        others = np.delete(curves, i, axis=0)
        om = _nanmean_sd(others)[0]
        diff = curves[i] - om
        both = np.isfinite(diff)
        if not both.any():
            continue
        dist = _rms(diff) / peak
        spread = _rms(others - om) / peak
        felt = float(np.mean(jnd.perceptible(diff[both], om[both])))
        if not (dist > factor * spread and felt >= min_perceptible):
            continue
        worst, worst_z = None, 0.0
        for key, label, _ in METRICS:
            vals = [m.get(key) for j, m in enumerate(metrics) if j != i]
            vi = metrics[i].get(key)
            vals = [v for v in vals if v is not None]
            if vi is None or len(vals) < 2:
                continue
            mu, sd = float(np.mean(vals)), float(np.std(vals, ddof=1))
            z = abs(vi - mu) / max(sd, 1e-3 * max(abs(mu), 1e-9))
            if z > worst_z:
                worst, worst_z = label, z
        what = f" (most different: {worst})" if worst else ""
        out.append(Deviation(
            labels[i], dist, spread, worst,
            f"cut {labels[i]} deviates from its siblings by {dist:.1%} of peak (RMS; siblings "
            f"agree within {spread:.1%}), perceptibly over {felt:.0%} of the stroke{what}: inspect "
            "it for burrs, kerf or assembly errors and re-cut it if it looks wrong",
        ))
    return tuple(out)


def summarize_profile(
    name: str,
    cuts: Sequence[CutData],
    *,
    estimate: Any | None = None,
    limits: Limits | None = None,
    jnd: JND | None = None,
    step_mm: float = 0.2,
) -> ProfileSummary:
    """Analyse the cuts of one profile (see the module docstring)."""
    if not cuts:
        raise AnalysisError(f"batch: profile {name!r} has no cuts")
    jnd = jnd or JND()
    zeroed = []
    for c in cuts:
        x = np.asarray(c.disp_mm, dtype=float)
        zeroed.append(x - rest_zero_mm(x, c.direction))
    if estimate is not None:
        grid = np.asarray(estimate.d_mm, dtype=float)
    else:
        travel = min(float(np.nanmax(x)) for x in zeroed)
        if not travel > step_mm:
            raise AnalysisError(f"batch: profile {name!r} has a cut with no travel")
        grid = np.arange(0.0, travel + step_mm / 2, step_mm)

    results, press_rows, rel_rows = [], [], []
    ref = half = None
    flags: list[str] = []
    if limits is not None and limits.reference == "estimate" and estimate is None:
        flags.append("no estimate (no profile in the run files), so no verdict against one")
        limits = None
    if limits is not None:
        ref, half = limits.band(grid, None if estimate is None else estimate.forward_n)
    for c, x in zip(cuts, zeroed):
        y = np.asarray(c.force_n, dtype=float)
        kp = key_points(c.disp_mm, y, direction=c.direction, contact=c.contact, frame="rest")
        pmask, rmask = direction_masks(x, c.direction)
        press = bin_curve(x[pmask], y[pmask], grid)
        release = bin_curve(x[rmask], y[rmask], grid)
        cmp = None
        if estimate is not None:
            try:
                cmp = compare_samples(x, y, estimate, direction=c.direction, zero_mm=0.0,
                                      name=c.label, jnd=jnd)
            except AnalysisError as exc:
                flags.append(f"cut {c.label}: not compared ({exc})")
        inside = passed = None
        if ref is not None:
            ok = press.filled & np.isfinite(ref) & ~rest_bins(grid)
            if np.any(ok):
                inside = float(np.mean(np.abs(press.force_n[ok] - ref[ok]) <= half[ok]))
                passed = inside >= limits.min_inside
            else:
                passed = False
                inside = 0.0
        results.append(CutResult(c.label, c.cut, kp, cmp, press, release,
                                 _cut_metrics(kp, cmp), inside, passed))
        press_rows.append(press.force_n)
        rel_rows.append(release.force_n)

    pstack, rstack = np.vstack(press_rows), np.vstack(rel_rows)
    pmean, psd = _nanmean_sd(pstack)
    rmean, rsd = _nanmean_sd(rstack)
    stats = []
    for key, label, unit in METRICS:
        vals = tuple(r.metrics.get(key) for r in results)
        if all(v is None for v in vals):
            continue
        mean, sd, cv = _stats(vals)
        stats.append(MetricStats(key, label, unit, vals, mean, sd, cv))
    devs = find_deviations([r.label for r in results], pstack, [r.metrics for r in results], jnd=jnd)
    flags += [d.message for d in devs]
    verdict = None
    if limits is not None:
        verdict = all(bool(r.passed) for r in results)
        for r in results:
            if not r.passed:
                flags.append(f"cut {r.label} FAILS the limits: {r.inside_fraction:.0%} of the "
                             f"press curve inside the band (needs {limits.min_inside:.0%})")
    for r in results:
        if r.comparison is not None:
            flags += [f"cut {r.label}: {w}" for w in r.comparison.warnings]
            if r.comparison.peak_perceptible:
                flags.append(
                    f"cut {r.label}: peak differs from the estimate by "
                    f"{r.comparison.peak_meas_n - r.comparison.peak_est_n:+.3f} N, "
                    f"perceptible (JND {jnd.weber:.0%})")
    return ProfileSummary(name, grid, pmean, psd, rmean, rsd, tuple(results), tuple(stats),
                          devs, estimate, limits, verdict, tuple(flags))


def load_limits(path: str | Path) -> dict[str, Limits]:
    """Read per-profile limits from JSON: ``{"default": {...}, "profiles": {name: {...}}}``.

    Each entry holds the fields of :class:`Limits`; a golden curve is given inline as
    ``"golden": [[d_mm, force_n], ...]`` or as ``"golden_run": "path/to/run.h5"`` (relative to
    the limits file). The key ``"*"`` in the result is the file's default; profiles that the
    file does not cover get :func:`default_limits` (see ``docs/reports.md``).
    """
    p = Path(path)
    from station.model.jsonfile import load_json

    doc = load_json(p, what="limits file", error=AnalysisError)
    if not isinstance(doc, dict):
        raise AnalysisError(f"limits file {p}: expected a JSON object")
    unknown = set(doc) - {"default", "profiles", "comment"}
    if unknown:
        raise AnalysisError(f"limits file {p}: unknown top-level keys: {', '.join(sorted(unknown))} "
                            "(expected default, profiles)")
    if not isinstance(doc.get("profiles") or {}, dict):
        raise AnalysisError(f"limits file {p}: profiles must be an object of profile name -> limits")

    def one(entry: Any, where: str) -> Limits:
        if not isinstance(entry, dict):
            raise AnalysisError(f"limits file {p}: {where} must be an object")
        e = dict(entry)
        golden = e.pop("golden", None)
        allowed = {"tolerance_rel", "tolerance_n", "reference", "min_inside", "golden_run"}
        for key in ("tolerance_rel", "tolerance_n", "min_inside"):
            if key in e and (isinstance(e[key], bool) or not isinstance(e[key], (int, float))):
                raise AnalysisError(f"limits file {p}: {where}.{key} must be a number, not {e[key]!r}")
        unknown = set(e) - allowed
        if unknown:
            raise AnalysisError(f"limits file {p}: unknown keys in {where}: {', '.join(sorted(unknown))}")
        if golden is not None:
            try:
                arr = np.asarray(golden, dtype=float)
                assert arr.ndim == 2 and arr.shape[1] == 2
            except (ValueError, TypeError, AssertionError):
                raise AnalysisError(f"limits file {p}: {where}.golden must be [[d_mm, force_n], ...]") from None
            e.update(golden_d_mm=tuple(arr[:, 0]), golden_force_n=tuple(arr[:, 1]))
            e.setdefault("reference", "golden")
        if e.get("golden_run") is not None:
            run_path = Path(str(e["golden_run"]))
            e["golden_run"] = str(run_path if run_path.is_absolute() else p.parent / run_path)
            e.setdefault("reference", "golden")
        return Limits(**e, source=f"limits file {p.name}")

    out = {}
    if "default" in doc:
        out["*"] = one(doc["default"], "default")
    for name, entry in (doc.get("profiles") or {}).items():
        out[str(name)] = one(entry, f"profiles.{name}")
    return out
