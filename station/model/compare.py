"""Measured vs estimated: how close the built-in estimator is to a run.

The measured press and release samples (displacement zero at rest) are resampled onto the
estimator's grid as bin means with counts (:func:`~station.model.curves.bin_curve`; empty bins
stay empty). Press is compared with the estimate's forward curve, release with its reverse
curve, over the bins that hold data. The bin at the rest position (d = 0) is left out of the
errors: there the estimate steps up to the base spring's preload while the measured slider
still rests on its stop, so its difference is the preload step (reported on its own as
``preload_err_n``), not an error of the curve. Hysteresis is the loop area of each complete
cycle on the samples (:mod:`station.model.hysteresis`). See ``docs/analysis.md`` for every
definition.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.signal import find_peaks

from station.errors import AnalysisError
from station.model.curves import (
    BinnedCurve,
    area_between,
    bin_curve,
    direction_masks,
    grid_edges,
    ranges_of,
    rest_zero_mm,
)
from station.model.hysteresis import hysteresis

#: Default Weber fraction for force (a 10 % difference is just noticeable).
DEFAULT_WEBER = 0.10
#: Below this force Weber's law does not hold; differences smaller than it are not perceptible.
DEFAULT_JND_FLOOR_N = 0.05
#: Extrema must stand out by this fraction of the curve's force span.
EXTREMUM_PROMINENCE = 0.05
#: A measured extremum matches an estimated one of the same kind within this distance, mm.
MATCH_WINDOW_MM = 1.5


@dataclass(frozen=True)
class JND:
    """Just-noticeable difference for force: |ΔF| > max(weber × |F_ref|, floor_n)."""

    weber: float = DEFAULT_WEBER
    floor_n: float = DEFAULT_JND_FLOOR_N

    def __post_init__(self) -> None:
        if not 0 < self.weber < 1:
            raise AnalysisError(f"JND: the Weber fraction must be in (0, 1), not {self.weber:g}")
        if self.floor_n < 0:
            raise AnalysisError("JND: the floor must not be negative")

    def threshold_n(self, ref_n: np.ndarray | float) -> np.ndarray:
        return np.maximum(self.weber * np.abs(np.asarray(ref_n, dtype=float)), self.floor_n)

    def perceptible(self, diff_n: np.ndarray | float, ref_n: np.ndarray | float) -> np.ndarray:
        return np.abs(np.asarray(diff_n, dtype=float)) > self.threshold_n(ref_n)


@dataclass(frozen=True)
class CurveMetrics:
    """Errors of one measured direction against its estimated curve."""

    direction: str
    """"press" (vs forward) or "release" (vs reverse)."""
    n_bins: int
    """Grid points compared: holding measured data, past the rest position."""
    n_samples: int
    coverage: float
    """Fraction of the estimator's grid points past the rest position holding data."""
    rmse_n: float
    rmse_rel: float
    """RMSE over the estimate's peak |force|."""
    max_err_n: float
    """Largest |measured − estimate|, N (signed value in ``max_err_signed_n``)."""
    max_err_signed_n: float
    max_err_at_mm: float
    mean_err_n: float
    gain: float
    """a in measured = a·estimate + b (gradient difference)."""
    offset_n: float
    """b in measured = a·estimate + b (parallel offset), N."""
    perceptible_fraction: float
    """Fraction of the compared bins where the difference exceeds the JND."""
    preload_err_n: float | None = None
    """Measured − estimate at the rest position (d = 0), N: the preload step, not in the
    errors above (None when that bin holds no data or is not on the grid)."""

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class ExtremumMatch:
    """An estimated peak or valley and the measured one it lines up with (if any)."""

    kind: str
    """"peak" or "valley"."""
    est_disp_mm: float
    est_force_n: float
    meas_disp_mm: float | None
    meas_force_n: float | None
    perceptible: bool | None
    """Whether the force error exceeds the JND (None when unmatched)."""

    @property
    def disp_err_mm(self) -> float | None:
        return None if self.meas_disp_mm is None else self.meas_disp_mm - self.est_disp_mm

    @property
    def force_err_n(self) -> float | None:
        return None if self.meas_force_n is None else self.meas_force_n - self.est_force_n

    @property
    def matched(self) -> bool:
        return self.meas_disp_mm is not None

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "est_disp_mm": self.est_disp_mm,
            "est_force_n": self.est_force_n,
            "meas_disp_mm": self.meas_disp_mm,
            "meas_force_n": self.meas_force_n,
            "disp_err_mm": self.disp_err_mm,
            "force_err_n": self.force_err_n,
            "perceptible": self.perceptible,
        }


@dataclass(frozen=True)
class Comparison:
    """A run (or a set of cuts) against the estimate of its mechanism."""

    name: str
    grid_mm: np.ndarray
    estimate_forward_n: np.ndarray
    estimate_reverse_n: np.ndarray
    press: BinnedCurve
    release: BinnedCurve
    press_metrics: CurveMetrics
    release_metrics: CurveMetrics | None
    extrema: tuple[ExtremumMatch, ...]
    hysteresis_meas_nmm: float | None
    hysteresis_est_nmm: float
    sticking_meas_mm: tuple[tuple[float, float], ...]
    sticking_est_mm: tuple[tuple[float, float], ...]
    sticking_overlap_mm: float
    jnd: JND
    peak_meas_n: float
    peak_est_n: float
    peak_perceptible: bool
    zero_mm: float
    """Raw displacement taken as zero (the rest position), mm."""
    warnings: tuple[str, ...] = field(default=())

    @property
    def extrema_matched(self) -> int:
        return sum(1 for e in self.extrema if e.matched)

    @property
    def perceptible(self) -> bool:
        """Does any compared difference exceed the JND (any bin, or the peak)?"""
        rel = self.release_metrics.perceptible_fraction if self.release_metrics else 0.0
        return bool(self.peak_perceptible or self.press_metrics.perceptible_fraction > 0 or rel > 0)

    def to_dict(self) -> dict[str, Any]:
        """The ``station compare --json`` object (no arrays)."""
        pm = self.press_metrics
        return {
            "name": self.name,
            "rmse_n": pm.rmse_n,
            "rmse_rel": pm.rmse_rel,
            "max_err_n": pm.max_err_n,
            "max_err_at_mm": pm.max_err_at_mm,
            "gain": pm.gain,
            "offset_n": pm.offset_n,
            "press": pm.to_dict(),
            "release": None if self.release_metrics is None else self.release_metrics.to_dict(),
            "peak_meas_n": self.peak_meas_n,
            "peak_est_n": self.peak_est_n,
            "peak_perceptible": self.peak_perceptible,
            "extrema": [e.to_dict() for e in self.extrema],
            "extrema_matched": self.extrema_matched,
            "hysteresis_meas_nmm": self.hysteresis_meas_nmm,
            "hysteresis_est_nmm": self.hysteresis_est_nmm,
            "sticking_meas_mm": [list(r) for r in self.sticking_meas_mm],
            "sticking_est_mm": [list(r) for r in self.sticking_est_mm],
            "sticking_overlap_mm": self.sticking_overlap_mm,
            "jnd": {"weber": self.jnd.weber, "floor_n": self.jnd.floor_n},
            "perceptible": self.perceptible,
            "zero_mm": self.zero_mm,
            "warnings": list(self.warnings),
        }


# --------------------------------------------------------------------------------------------


def rest_bins(d_mm: np.ndarray) -> np.ndarray:
    """Mask of the grid points at the rest position (d <= 0), where the preload step is."""
    return np.asarray(d_mm, dtype=float) <= 1e-9


def curve_metrics(direction: str, meas: BinnedCurve, est_n: np.ndarray, jnd: JND) -> CurveMetrics:
    """Errors of a binned measured curve against the estimate on the same grid, past the rest
    position (see the module docstring); the difference at d = 0 is ``preload_err_n``."""
    est = np.asarray(est_n, dtype=float)
    at_rest = rest_bins(meas.d_mm)
    usable = meas.filled & np.isfinite(est)
    ok = usable & ~at_rest
    n = int(np.count_nonzero(ok))
    preload = None
    if np.any(usable & at_rest):
        i0 = int(np.flatnonzero(usable & at_rest)[-1])
        preload = float(meas.force_n[i0] - est[i0])
    if n == 0:
        raise AnalysisError(f"compare: no {direction} samples inside the estimator's range")
    m, e, d = meas.force_n[ok], est[ok], meas.d_mm[ok]
    err = m - e
    scale = float(np.max(np.abs(est))) or 1.0
    imax = int(np.argmax(np.abs(err)))
    if n >= 2 and np.ptp(e) > 0:
        gain, offset = np.polyfit(e, m, 1)
    else:
        gain, offset = 1.0, float(np.mean(err))
    return CurveMetrics(
        direction=direction,
        n_bins=n,
        n_samples=int(meas.count[ok].sum()),
        coverage=n / max(1, int(np.count_nonzero(~at_rest))),
        rmse_n=float(np.sqrt(np.mean(err * err))),
        rmse_rel=float(np.sqrt(np.mean(err * err))) / scale,
        max_err_n=float(abs(err[imax])),
        max_err_signed_n=float(err[imax]),
        max_err_at_mm=float(d[imax]),
        mean_err_n=float(np.mean(err)),
        gain=float(gain),
        offset_n=float(offset),
        perceptible_fraction=float(np.mean(jnd.perceptible(err, e))),
        preload_err_n=preload,
    )


def extrema(d_mm: np.ndarray, force_n: np.ndarray, *, prominence: float = EXTREMUM_PROMINENCE
            ) -> list[tuple[str, float, float]]:
    """Interior peaks and valleys of a curve as (kind, d_mm, force_n), in order of d.

    NaN bins are dropped first (they are not filled in); an extremum must stand out by
    ``prominence`` × the force span of the curve.
    """
    d = np.asarray(d_mm, dtype=float)
    f = np.asarray(force_n, dtype=float)
    ok = np.isfinite(f)
    d, f = d[ok], f[ok]
    if f.size < 3 or np.ptp(f) <= 0:
        return []
    prom = prominence * float(np.ptp(f))
    out = [("peak", float(d[i]), float(f[i])) for i in find_peaks(f, prominence=prom)[0]]
    out += [("valley", float(d[i]), float(f[i])) for i in find_peaks(-f, prominence=prom)[0]]
    return sorted(out, key=lambda t: t[1])


def match_extrema(est: list[tuple[str, float, float]], meas: list[tuple[str, float, float]],
                  jnd: JND, *, window_mm: float = MATCH_WINDOW_MM) -> tuple[ExtremumMatch, ...]:
    """Pair each estimated extremum with the nearest unused measured one of the same kind."""
    used: set[int] = set()
    out = []
    for kind, d, f in est:
        best, best_dist = None, window_mm
        for j, (mk, md, _) in enumerate(meas):
            if mk == kind and j not in used and abs(md - d) <= best_dist:
                best, best_dist = j, abs(md - d)
        if best is None:
            out.append(ExtremumMatch(kind, d, f, None, None, None))
            continue
        used.add(best)
        _, md, mf = meas[best]
        out.append(ExtremumMatch(kind, d, f, md, mf, bool(jnd.perceptible(mf - f, f))))
    return tuple(out)


def measured_sticking(press: BinnedCurve, release: BinnedCurve, *, threshold_n: float
                      ) -> tuple[tuple[float, float], ...]:
    """Ranges where the measured slider would stick on the way back, as (from, to) bin edges, mm.

    A release bin sticks when its force is below ``-threshold_n`` (a probe fixed to the slider
    has to pull it back: left alone it would stay), or when it is at most ``threshold_n`` while
    the press force at the same displacement is above it (a free probe lost the slider, which
    stopped pushing back).
    """
    ok = release.filled
    pulled = ok & (release.force_n < -threshold_n)
    lost = ok & press.filled & (release.force_n <= threshold_n) & (press.force_n > threshold_n)
    edges = grid_edges(release.d_mm)
    return tuple((float(edges[a]), float(edges[b + 1])) for a, b in ranges_of(pulled | lost))


def _overlap_mm(a: tuple[tuple[float, float], ...], b: tuple[tuple[float, float], ...]) -> float:
    return float(sum(max(0.0, min(a1, b1) - max(a0, b0)) for a0, a1 in a for b0, b1 in b))


def compare_samples(
    disp_mm: np.ndarray,
    force_n: np.ndarray,
    estimate: Any,
    *,
    direction: np.ndarray | None = None,
    name: str | None = None,
    jnd: JND | None = None,
    zero_mm: float | None = None,
    stick_threshold_n: float | None = None,
) -> Comparison:
    """Compare a run's samples (raw displacement mm, force N) with an estimate.

    ``estimate`` is a :class:`station.model.estimator.Estimate` (anything with ``d_mm``,
    ``forward_n``, ``reverse_n`` and optionally ``sticking_mm`` and ``name``). The rest position
    is subtracted from the displacements unless ``zero_mm`` is given.
    """
    jnd = jnd or JND()
    x = np.asarray(disp_mm, dtype=float)
    y = np.asarray(force_n, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or x.size < 2:
        raise AnalysisError("compare: displacement and force must be 1-D, equal length, >= 2")
    grid = np.asarray(estimate.d_mm, dtype=float)
    fwd = np.asarray(estimate.forward_n, dtype=float)
    rev = np.asarray(estimate.reverse_n, dtype=float)
    zero = rest_zero_mm(x, direction) if zero_mm is None else float(zero_mm)
    x = x - zero
    pmask, rmask = direction_masks(x, direction)
    press = bin_curve(x[pmask], y[pmask], grid)
    release = bin_curve(x[rmask], y[rmask], grid)
    warnings: list[str] = []

    pm = curve_metrics("press", press, fwd, jnd)
    rm = None
    if release.filled.any():
        rm = curve_metrics("release", release, rev, jnd)
    else:
        warnings.append("no release samples inside the estimator's range")
    if pm.coverage < 0.8:
        warnings.append(f"press covers only {pm.coverage:.0%} of the estimated travel")

    pressed = press.force_n[press.filled]
    peak_meas = float(np.max(pressed))
    peak_est = float(np.max(fwd))
    ex = match_extrema(extrema(grid, fwd), extrema(grid, press.force_n), jnd)

    h_meas = hysteresis(x, y, direction).mean_nmm
    h_est = area_between(grid, fwd, rev)
    thr = stick_threshold_n if stick_threshold_n is not None else max(0.02, 0.02 * peak_meas)
    st_meas = measured_sticking(press, release, threshold_n=thr)
    st_est = tuple((float(a), float(b)) for a, b in getattr(estimate, "sticking_mm", ()) or ())
    return Comparison(
        name=name or getattr(estimate, "name", "run"),
        grid_mm=grid,
        estimate_forward_n=fwd,
        estimate_reverse_n=rev,
        press=press,
        release=release,
        press_metrics=pm,
        release_metrics=rm,
        extrema=ex,
        hysteresis_meas_nmm=h_meas,
        hysteresis_est_nmm=h_est,
        sticking_meas_mm=st_meas,
        sticking_est_mm=st_est,
        sticking_overlap_mm=_overlap_mm(st_meas, st_est),
        jnd=jnd,
        peak_meas_n=peak_meas,
        peak_est_n=peak_est,
        peak_perceptible=bool(jnd.perceptible(peak_meas - peak_est, peak_est)),
        zero_mm=zero,
        warnings=tuple(warnings),
    )
