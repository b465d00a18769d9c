"""Spring characterization: linear fits of force vs deflection and correction factors.

All inputs are NumPy arrays in SI units of the station (deflection in mm, force in N). Nothing
here reads a run file; :mod:`station.cli.fit` and the reports turn runs into arrays.

Methods (see ``docs/analysis.md``):

- :func:`fit_line` fits ``F = k x`` (through the origin, as the paper) or ``F = k x + b``, and
  gives k's standard error, R², the residual RMS and the range used; optionally weighted.
- :func:`density_weights` weights samples by the displacement each one stands for, so that a
  slow stretch of a stroke (many samples) counts no more than a fast one.
- :func:`fit_spring` fits press and release separately and pools them with equal weight per
  direction and density weights within each, so neither the hysteresis (press above release)
  nor how densely either direction was sampled can bias the pooled k.
- :func:`auto_fit_range` chooses the linear part of a loading curve, leaving out the contact
  onset (slack, seating) and a bottom-out, in the spirit of Bluehill's automatic slope.
- :func:`correction_factor` is the paper's best-fit multiplier between simulated and measured
  forces, ``c = Σ(F_meas·F_sim) / Σ(F_sim²)``.
- :func:`load_fea_csv` reads a displacement vs reaction-force table as exported by a Fusion 360
  static study (any CSV with a displacement and a force column, units in the header).
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from station.errors import AnalysisError

#: Paper values of the correction factor (mean, SD) per spring family.
PAPER_FACTORS: dict[str, tuple[float, float]] = {"side": (0.57, 0.022), "base": (0.49, 0.005)}

#: Minimum number of points for a fit.
MIN_FIT_POINTS = 5
#: The automatic range tolerates a window slope this many standard errors off (noise).
SLOPE_SE_FACTOR = 2.5


@dataclass(frozen=True)
class LinearFit:
    """A least-squares line through force (N) vs deflection (mm)."""

    k_n_per_mm: float
    """Slope: the spring coefficient, N/mm."""
    intercept_n: float
    """Force at zero deflection, N (0.0 for a fit through the origin)."""
    through_origin: bool
    r2: float
    """Coefficient of determination. Through the origin it is the uncentred R² (1 - SSR/Σy²),
    as spreadsheet "set intercept = 0" fits report it; with an intercept, the usual one."""
    residual_rms_n: float
    """Root mean square of the residuals, N."""
    n_points: int
    range_mm: tuple[float, float]
    """Deflection range the fit used, mm."""
    k_se_n_per_mm: float = float("nan")
    """Standard error of the slope, N/mm (NaN with too few points for one)."""

    def predict(self, x_mm: np.ndarray) -> np.ndarray:
        return self.k_n_per_mm * np.asarray(x_mm, dtype=float) + self.intercept_n

    def to_dict(self) -> dict:
        return {
            "k_n_per_mm": self.k_n_per_mm,
            "intercept_n": self.intercept_n,
            "through_origin": self.through_origin,
            "r2": self.r2,
            "residual_rms_n": self.residual_rms_n,
            "n_points": self.n_points,
            "range_mm": list(self.range_mm),
            "k_se_n_per_mm": self.k_se_n_per_mm,
        }


@dataclass(frozen=True)
class DirectionFit:
    """The spring coefficient from one stroke direction of a sample (same range and zero)."""

    direction: str
    """"press" (loading) or "release" (unloading)."""
    k_n_per_mm: float
    k_se_n_per_mm: float
    n_points: int
    r2: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class SpringFit:
    """The characterization of one spring sample (one run) or one stroke of it.

    The deflection's origin is where the spring starts to carry load. With ``zero="onset"``
    (the default) it is found by the fit with an intercept (``onset_mm = -b/k``), because the
    probe seats on the spring somewhere in the first few tenths of a millimetre; then the fit
    through the origin of the deflection and the fit with an intercept have the same slope.
    With ``zero="recorded"`` the deflection is the displacement as recorded, as in the paper.
    """

    label: str
    k_n_per_mm: float
    """The spring coefficient: slope through the origin of the deflection, N/mm."""
    onset_mm: float
    """Recorded displacement taken as zero deflection, mm."""
    zero: str
    """"onset" or "recorded" (see the class docstring)."""
    origin: LinearFit
    """Through the origin of the recorded displacement (the paper's fit)."""
    intercept: LinearFit
    """With an intercept, on the recorded displacement."""
    factor: float | None = None
    """Correction factor against the FEA data, if given."""
    fea_slope_n_per_mm: float | None = None
    """Slope of the FEA data over the fit range (or the table slope), N/mm."""
    strokes: tuple["SpringFit", ...] = field(default=())
    """Per-stroke fits of the same sample (empty for a stroke fit)."""
    directions: tuple[DirectionFit, ...] = field(default=())
    """Press and release fitted on their own (empty when the samples carry no direction)."""

    @property
    def k_se_n_per_mm(self) -> float:
        """Standard error of ``k_n_per_mm``, N/mm."""
        return self.primary.k_se_n_per_mm

    def direction(self, name: str) -> DirectionFit | None:
        return next((d for d in self.directions if d.direction == name), None)

    @property
    def primary(self) -> LinearFit:
        """The fit that gave ``k_n_per_mm`` (its R² and residual RMS are the ones to quote)."""
        return self.intercept if self.zero == "onset" else self.origin

    @property
    def r2(self) -> float:
        return self.primary.r2

    @property
    def residual_rms_n(self) -> float:
        return self.primary.residual_rms_n

    @property
    def range_mm(self) -> tuple[float, float]:
        return self.primary.range_mm

    def to_dict(self) -> dict:
        out = {
            "label": self.label,
            "k_n_per_mm": self.k_n_per_mm,
            "k_se_n_per_mm": self.k_se_n_per_mm,
            "r2": self.r2,
            "residual_rms_n": self.residual_rms_n,
            "range_mm": list(self.range_mm),
            "n_points": self.primary.n_points,
            "zero": self.zero,
            "onset_mm": self.onset_mm,
            "through_origin": self.origin.to_dict(),
            "with_intercept": self.intercept.to_dict(),
        }
        if self.factor is not None:
            out["factor"] = self.factor
            out["fea_slope_n_per_mm"] = self.fea_slope_n_per_mm
        if self.strokes:
            out["strokes"] = [s.to_dict() for s in self.strokes]
        if self.directions:
            out["directions"] = {d.direction: d.to_dict() for d in self.directions}
        return out


@dataclass(frozen=True)
class FactorSummary:
    """Mean and SD of the correction factor (and k) over the samples of one spring family."""

    kind: str
    """"side" or "base"."""
    n_samples: int
    factor_mean: float | None
    factor_sd: float | None
    k_mean_n_per_mm: float
    k_sd_n_per_mm: float
    k_cv: float
    paper_factor: float | None
    paper_sd: float | None

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "n_samples": self.n_samples,
            "factor_mean": self.factor_mean,
            "factor_sd": self.factor_sd,
            "k_mean_n_per_mm": self.k_mean_n_per_mm,
            "k_sd_n_per_mm": self.k_sd_n_per_mm,
            "k_cv": self.k_cv,
            "paper_factor": self.paper_factor,
            "paper_sd": self.paper_sd,
        }


@dataclass(frozen=True)
class FEACurve:
    """Simulated force vs displacement of a spring (e.g. a Fusion 360 static study)."""

    disp_mm: np.ndarray
    force_n: np.ndarray
    source: str = "fea"

    def force_at(self, x_mm: np.ndarray) -> np.ndarray:
        """Simulated force at ``x_mm``, linear interpolation; NaN outside the simulated range."""
        x = np.asarray(x_mm, dtype=float)
        return np.interp(x, self.disp_mm, self.force_n, left=np.nan, right=np.nan)

    @property
    def slope_n_per_mm(self) -> float:
        """Least-squares slope through the origin of the whole curve, N/mm."""
        return fit_line(self.disp_mm, self.force_n, through_origin=True, min_points=2).k_n_per_mm


# --------------------------------------------------------------------------------------------
# Fits


def fit_line(
    x_mm: np.ndarray,
    force_n: np.ndarray,
    *,
    through_origin: bool = True,
    min_points: int = MIN_FIT_POINTS,
    weights: np.ndarray | None = None,
) -> LinearFit:
    """Least-squares line of ``force_n`` on ``x_mm``; NaNs are ignored.

    ``weights`` (>= 0, any scale) makes it a weighted fit: R², the residual RMS and the slope's
    standard error are then weighted too (weights rescaled to mean 1, so that with equal
    weights every number is the unweighted one). Raises :class:`AnalysisError` when fewer than
    ``min_points`` finite points remain or the deflections do not vary.
    """
    x = np.asarray(x_mm, dtype=float).ravel()
    y = np.asarray(force_n, dtype=float).ravel()
    if x.shape != y.shape:
        raise AnalysisError("fit: deflection and force arrays differ in length")
    w = np.ones_like(x) if weights is None else np.asarray(weights, dtype=float).ravel()
    if w.shape != x.shape:
        raise AnalysisError("fit: weights and samples differ in length")
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(w) & (w >= 0)
    x, y, w = x[ok], y[ok], w[ok]
    if x.size < min_points:
        raise AnalysisError(f"fit: only {x.size} usable points (need at least {min_points})")
    if not np.sum(w) > 0:
        raise AnalysisError("fit: every weight is zero")
    w = w * (w.size / float(np.sum(w)))
    if through_origin:
        sxx = float(np.dot(w * x, x))
        if sxx <= 0.0:
            raise AnalysisError("fit: all deflections are zero")
        k = float(np.dot(w * x, y)) / sxx
        b = 0.0
        resid = y - k * x
        ss_tot = float(np.dot(w * y, y))
        dof = x.size - 1
    else:
        xm, ym = float(np.dot(w, x) / w.size), float(np.dot(w, y) / w.size)
        dx = x - xm
        sxx = float(np.dot(w * dx, dx))
        if sxx <= 0.0:
            raise AnalysisError("fit: the deflection does not vary over the fit range")
        k = float(np.dot(w * dx, y - ym)) / sxx
        b = ym - k * xm
        resid = y - (k * x + b)
        ss_tot = float(np.dot(w * (y - ym), y - ym))
        dof = x.size - 2
    ss_res = float(np.dot(w * resid, resid))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0.0 else (1.0 if ss_res == 0.0 else 0.0)
    se = math.sqrt(ss_res / dof / sxx) if dof > 0 else float("nan")
    return LinearFit(
        k_n_per_mm=k,
        intercept_n=b,
        through_origin=through_origin,
        r2=r2,
        residual_rms_n=math.sqrt(ss_res / x.size),
        n_points=int(x.size),
        range_mm=(float(x.min()), float(x.max())),
        k_se_n_per_mm=se,
    )


def density_weights(x_mm: np.ndarray) -> np.ndarray:
    """Weight of each sample: the stretch of displacement it stands for, mm.

    Half the distance to its neighbours in sorted order (the end samples get half their one
    gap), so samples piled up at one place — a slow stretch, a dwell — share the weight of
    that place instead of each counting in full: a least-squares fit with these weights
    approximates the integral over the displacement, whatever the sampling density.
    """
    x = np.asarray(x_mm, dtype=float).ravel()
    if x.size < 2:
        return np.ones_like(x)
    order = np.argsort(x, kind="stable")
    xs = x[order]
    gaps = np.diff(xs)
    cell = np.empty_like(xs)
    cell[0] = gaps[0] / 2
    cell[-1] = gaps[-1] / 2
    cell[1:-1] = (gaps[:-1] + gaps[1:]) / 2
    out = np.empty_like(x)
    out[order] = cell
    if not np.sum(out) > 0:
        return np.ones_like(x)
    return out


def direction_weights(x_mm: np.ndarray, direction: np.ndarray | None) -> np.ndarray:
    """Density weights within each direction (+1 press, -1 release), each direction's weights
    summing to the same total, so both count alike however many samples either has."""
    x = np.asarray(x_mm, dtype=float).ravel()
    if direction is None:
        w = density_weights(x)
        return w / np.sum(w) if np.sum(w) > 0 else w
    d = np.asarray(direction).ravel()
    w = np.zeros_like(x)
    groups = [g for g in (d > 0, d < 0) if np.count_nonzero(g) >= 2]
    for g in groups:
        dw = density_weights(x[g])
        w[g] = dw / np.sum(dw) / len(groups) if np.sum(dw) > 0 else 1.0 / np.count_nonzero(g) / len(groups)
    return w


def auto_fit_range(
    x_mm: np.ndarray,
    force_n: np.ndarray,
    *,
    n_windows: int = 20,
    onset_fraction: float = 0.05,
    tolerance: float = 0.10,
) -> tuple[float, float]:
    """The linear part of a loading curve, as a deflection range (mm).

    The deflection span is cut into ``n_windows`` equal windows and a local slope (with its
    standard error) is fitted in each. Windows whose mean force is below ``onset_fraction`` of
    the peak force are the contact onset and are dropped. The reference slope is the median of
    the remaining local slopes; the range is the longest run of consecutive windows whose slope
    is within ``tolerance`` (relative) of it, widened by ``SLOPE_SE_FACTOR`` standard errors. This drops a soft onset (slope low) and a bottom-out (slope high) while
    keeping the whole elastic region. Falls back to the full span when the curve is too short.
    """
    x = np.asarray(x_mm, dtype=float).ravel()
    y = np.asarray(force_n, dtype=float).ravel()
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < MIN_FIT_POINTS:
        raise AnalysisError(f"fit: only {x.size} usable points (need at least {MIN_FIT_POINTS})")
    lo, hi = float(x.min()), float(x.max())
    if hi <= lo:
        raise AnalysisError("fit: the deflection does not vary")
    edges = np.linspace(lo, hi, n_windows + 1)
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n_windows - 1)
    peak = float(np.max(np.abs(y)))
    slopes = np.full(n_windows, np.nan)
    errors = np.full(n_windows, np.nan)
    for w in range(n_windows):
        sel = idx == w
        if np.count_nonzero(sel) < 4:
            continue
        xs, ys = x[sel], y[sel]
        if abs(float(ys.mean())) < onset_fraction * peak or np.ptp(xs) <= 0:
            continue
        dx = xs - xs.mean()
        sxx = float(np.dot(dx, dx))
        k = float(np.dot(dx, ys - ys.mean()) / sxx)
        resid = ys - ys.mean() - k * dx
        slopes[w] = k
        errors[w] = math.sqrt(float(np.dot(resid, resid)) / (xs.size - 2) / sxx)
    good = np.isfinite(slopes)
    if np.count_nonzero(good) < 2:
        return lo, hi
    ref = float(np.median(slopes[good]))
    if ref == 0.0:
        return lo, hi
    # A window is linear when its slope is within the tolerance of the reference, widened by
    # its own standard error so that noise alone (soft springs) does not break the range.
    allowed = tolerance * abs(ref) + SLOPE_SE_FACTOR * np.where(good, errors, 0.0)
    inside = good & (np.abs(slopes - ref) <= allowed)
    best_start, best_len, start = 0, 0, None
    for w in range(n_windows + 1):
        if w < n_windows and inside[w]:
            start = w if start is None else start
            continue
        if start is not None and w - start > best_len:
            best_start, best_len = start, w - start
        start = None
    if best_len == 0:
        return lo, hi
    return float(edges[best_start]), float(edges[best_start + best_len])


def fit_spring(
    x_mm: np.ndarray,
    force_n: np.ndarray,
    *,
    label: str = "sample",
    fit_range_mm: tuple[float, float] | None = None,
    fea: FEACurve | None = None,
    fea_slope_n_per_mm: float | None = None,
    zero: str = "onset",
    strokes: Sequence[tuple[np.ndarray, ...]] = (),
    direction: np.ndarray | None = None,
) -> SpringFit:
    """Fit one spring sample: both lines, and the correction factor if FEA data is given.

    ``x_mm``/``force_n`` are the samples to fit (recorded displacement, mm; force, N), and
    ``direction`` their stroke labels (+1 press, -1 release) when known: then press and release
    are also fitted on their own (``directions``), and the pooled fit weights the samples by
    :func:`direction_weights` (equal weight per direction, density weights within), so that
    neither the hysteresis nor the sampling density can bias it. Without labels the samples
    are density-weighted as one set. ``fit_range_mm`` is a manual range of recorded
    displacement; otherwise :func:`auto_fit_range` chooses it. The same range is used for the per-stroke fits given as ``strokes`` (tuples of
    displacement, force and optionally direction arrays). The FEA force is evaluated at the
    deflection (see :class:`SpringFit` for its zero).
    """
    if fea is not None and fea_slope_n_per_mm is not None:
        raise AnalysisError("fit: give either an FEA curve or an FEA slope, not both")
    if zero not in ("onset", "recorded"):
        raise AnalysisError(f"fit: zero must be 'onset' or 'recorded', not {zero!r}")
    if fea_slope_n_per_mm is not None and not fea_slope_n_per_mm > 0:
        raise AnalysisError("fit: the FEA slope must be positive (N/mm)")
    x = np.asarray(x_mm, dtype=float)
    y = np.asarray(force_n, dtype=float)
    dirn = None if direction is None else np.asarray(direction).ravel()
    if dirn is not None and dirn.shape != x.shape:
        raise AnalysisError("fit: direction labels and samples differ in length")
    lo, hi = fit_range_mm if fit_range_mm is not None else auto_fit_range(x, y)
    if not lo < hi:
        raise AnalysisError(f"fit: empty fit range {lo:g}..{hi:g} mm")

    def one(xs: np.ndarray, ys: np.ndarray, ds: np.ndarray | None, name: str,
            subs: tuple[SpringFit, ...]) -> SpringFit:
        sel = (xs >= lo) & (xs <= hi)
        xs, ys = xs[sel], ys[sel]
        ds = None if ds is None else ds[sel]
        w = direction_weights(xs, ds)
        origin = fit_line(xs, ys, through_origin=True, weights=w)
        inter = fit_line(xs, ys, through_origin=False, weights=w)
        if zero == "onset":
            k = inter.k_n_per_mm
            onset = -inter.intercept_n / k if k != 0 else 0.0
        else:
            k, onset = origin.k_n_per_mm, 0.0
        dirs: list[DirectionFit] = []
        if ds is not None:
            for dname, g in (("press", ds > 0), ("release", ds < 0)):
                if np.count_nonzero(g) < MIN_FIT_POINTS:
                    continue
                try:
                    lf = fit_line(xs[g], ys[g], through_origin=zero != "onset",
                                  weights=density_weights(xs[g]))
                except AnalysisError:
                    continue
                dirs.append(DirectionFit(dname, lf.k_n_per_mm, lf.k_se_n_per_mm, lf.n_points, lf.r2))
        defl = xs - onset
        factor = slope = None
        if fea is not None:
            sim = fea.force_at(defl)
            inside = np.isfinite(sim)
            covered = np.ptp(defl[inside]) if np.count_nonzero(inside) >= 2 else 0.0
            if np.count_nonzero(inside) < MIN_FIT_POINTS or covered < 0.5 * (hi - lo):
                raise AnalysisError(
                    f"fit: the FEA data ({fea.disp_mm.min():g}..{fea.disp_mm.max():g} mm) "
                    f"does not cover the fit range {lo - onset:g}..{hi - onset:g} mm of deflection"
                )
            factor = correction_factor(ys[inside], sim[inside], weights=w[inside])
            slope = fit_line(defl[inside], sim[inside], through_origin=True).k_n_per_mm
        elif fea_slope_n_per_mm is not None:
            factor = correction_factor(ys, fea_slope_n_per_mm * defl, weights=w)
            slope = float(fea_slope_n_per_mm)
        return SpringFit(name, k, onset, zero, origin, inter, factor, slope, subs, tuple(dirs))

    stroke_fits = tuple(
        one(np.asarray(st[0], float), np.asarray(st[1], float),
            None if len(st) < 3 or st[2] is None else np.asarray(st[2]).ravel(),
            f"{label} stroke {i + 1}", ())
        for i, st in enumerate(strokes)
    )
    return one(x, y, dirn, label, stroke_fits)


def correction_factor(force_meas_n: np.ndarray, force_sim_n: np.ndarray,
                      weights: np.ndarray | None = None) -> float:
    """Best-fit multiplier c minimizing Σw(F_meas − c·F_sim)²: c = Σw·F_meas·F_sim / Σw·F_sim²
    (the paper's, with w = 1; the spring fit passes its sample weights)."""
    m = np.asarray(force_meas_n, dtype=float).ravel()
    s = np.asarray(force_sim_n, dtype=float).ravel()
    if m.shape != s.shape:
        raise AnalysisError("correction factor: measured and simulated forces differ in length")
    w = np.ones_like(m) if weights is None else np.asarray(weights, dtype=float).ravel()
    ok = np.isfinite(m) & np.isfinite(s) & np.isfinite(w)
    den = float(np.dot(w[ok] * s[ok], s[ok]))
    if den <= 0.0:
        raise AnalysisError("correction factor: the simulated forces are all zero")
    return float(np.dot(w[ok] * m[ok], s[ok])) / den


def summarize_factors(kind: str, fits: Sequence[SpringFit]) -> FactorSummary:
    """Mean and sample SD (ddof=1) over samples, beside the paper's value for the family."""
    if not fits:
        raise AnalysisError("fit: no samples to summarize")
    ks = np.array([f.k_n_per_mm for f in fits])
    factors = np.array([f.factor for f in fits if f.factor is not None], dtype=float)
    sd = lambda a: float(np.std(a, ddof=1)) if a.size > 1 else 0.0  # noqa: E731
    k_mean = float(ks.mean())
    paper = PAPER_FACTORS.get(kind)
    return FactorSummary(
        kind=kind,
        n_samples=len(fits),
        factor_mean=float(factors.mean()) if factors.size else None,
        factor_sd=sd(factors) if factors.size else None,
        k_mean_n_per_mm=k_mean,
        k_sd_n_per_mm=sd(ks),
        k_cv=sd(ks) / k_mean if k_mean else float("nan"),
        paper_factor=paper[0] if paper else None,
        paper_sd=paper[1] if paper else None,
    )


# --------------------------------------------------------------------------------------------
# FEA data

_DISP_UNITS_MM = {"mm": 1.0, "m": 1000.0, "cm": 10.0, "um": 1e-3, "µm": 1e-3, "in": 25.4}
_FORCE_UNITS_N = {"n": 1.0, "mn": 1e-3, "kn": 1e3, "lbf": 4.4482216152605, "gf": 0.00980665}


def _unit_of(header: str, table: dict[str, float], default: str) -> float:
    m = re.search(r"[\(\[]\s*([^\)\]]+?)\s*[\)\]]", header)
    unit = (m.group(1) if m else default).strip().lower()
    if unit not in table:
        raise AnalysisError(f"FEA CSV: unknown unit {unit!r} in column {header!r}")
    return table[unit]


def parse_fea_csv(text: str, *, source: str = "fea") -> FEACurve:
    """Parse an FEA displacement vs reaction-force table.

    The header row is the first row with a column naming displacement (``disp``/``deflection``)
    and one naming force (``force``/``reaction``); units in brackets, e.g.
    ``Displacement (mm),Reaction Force (N)`` (the default units are mm and N). Rows before the
    header (study titles) are skipped; rows whose cells are not numbers end the table.
    """
    text = text.lstrip("\ufeff")
    head = text[:2000]
    semicolons = head.count(";") > head.count(",") // 2 and head.count(";") > 0
    delimiter = ";" if semicolons else ("\t" if head.count("\t") > head.count(",") else ",")
    try:
        rows = list(csv.reader(io.StringIO(text), delimiter=delimiter))
    except csv.Error as exc:  # e.g. a "cell" longer than the csv module's field limit
        raise AnalysisError(f"{source}: not an FEA table ({exc})") from None
    if semicolons:  # European exports: semicolons between cells, decimal commas inside them
        rows = [[c.replace(",", ".") for c in r] for r in rows]
    for h, row in enumerate(rows):
        low = [c.strip().lower() for c in row]
        di = next((i for i, c in enumerate(low) if "disp" in c or "deflection" in c), None)
        fi = next((i for i, c in enumerate(low) if "force" in c or "reaction" in c), None)
        if di is not None and fi is not None:
            break
    else:
        raise AnalysisError(
            f"{source}: no header with a displacement and a force column "
            "(e.g. 'Displacement (mm),Reaction Force (N)')"
        )
    dscale = _unit_of(row[di], _DISP_UNITS_MM, "mm")
    fscale = _unit_of(row[fi], _FORCE_UNITS_N, "n")
    xs, fs = [], []
    for r in rows[h + 1 :]:
        if not any(c.strip() for c in r):
            continue
        try:
            x, f = float(r[di]), float(r[fi])
        except (ValueError, IndexError):
            break
        xs.append(abs(x) * dscale)
        fs.append(abs(f) * fscale)
    if len(xs) < 2:
        raise AnalysisError(f"{source}: fewer than two numeric rows under the header")
    x = np.array(xs)
    order = np.argsort(x, kind="stable")
    x, f = x[order], np.array(fs)[order]
    if not np.all(np.isfinite(x)) or not np.all(np.isfinite(f)) or np.ptp(x) <= 0:
        raise AnalysisError(f"{source}: the displacements must be finite and vary")
    return FEACurve(x, f, source)


def load_fea_csv(path: str | Path) -> FEACurve:
    """Read an FEA CSV file (see :func:`parse_fea_csv`); :class:`AnalysisError` on bad input."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise AnalysisError(f"cannot read FEA file {p}: {exc.strerror or exc}") from exc
    return parse_fea_csv(text, source=p.name)
