"""The report's tables and texts as plain strings, for both the HTML page and the PDF.

Each ``*_table`` function returns a :class:`TableSpec` (header, rows of text cells, which
columns are numeric, which hold a verdict, and the caption), so the HTML report
(:mod:`station.reports.html`) and the PDF (:mod:`station.reports.pdf`) show the same tables
with the same numbers; the CSVs (:mod:`station.reports.tables`) hold the unrounded values.
Nothing here is HTML: the renderers escape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from station.model.batch import ProfileSummary
from station.reports.collect import BatchData, SpringFamily

NNBSP = "\u202f"


@dataclass(frozen=True)
class TableSpec:
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str
    numeric: tuple[int, ...] = ()
    verdicts: tuple[int, ...] = field(default=())
    """Columns whose cells are verdicts ("PASS", "FAIL", "no limits"), drawn as badges."""


def num(value: Any, digits: int = 3, unit: str = "") -> str:
    """A number for a table cell (``—`` when missing); unit appended when given."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return "—"
    text = f"{v:.{digits}f}" if abs(v) < 1e5 else f"{v:.3g}"
    if text.startswith("-") and float(text) == 0:
        text = text[1:]
    return f"{text}{NNBSP}{unit}" if unit else text


def pct(value: Any, digits: int = 1) -> str:
    if value is None or not math.isfinite(float(value)):
        return "—"
    return f"{100 * float(value):.{digits}f}{NNBSP}%"


def verdict(passed: bool | None) -> str:
    return "no limits" if passed is None else ("PASS" if passed else "FAIL")


CV_NOTE = "CV = SD / |mean|, left out (—) where the mean is within one SD of zero: there the SD says it."


def summary_table(data: BatchData) -> TableSpec:
    rows = []
    for p in data.summary.profiles:
        st = {s.key: s for s in p.stats}
        pk, rmse, gain, hyst = (st.get(k) for k in ("peak_force_n", "rmse_rel", "gain", "hysteresis_nmm"))
        rows.append((
            p.name,
            str(p.n_cuts),
            f"{num(pk.mean)} ± {num(pk.sd)}" if pk and pk.sd is not None else num(pk.mean if pk else None),
            pct(pk.cv) if pk else "—",
            pct(rmse.mean) if rmse else "—",
            num(gain.mean, 2) if gain else "—",
            num(hyst.mean, 2) if hyst else "—",
            ", ".join(f"cut {d.label}" for d in p.deviations) or "—",
            verdict(p.passed),
        ))
    return TableSpec(
        ("Profile", "Cuts", "Peak force (N)", "CV", "RMSE / peak", "Gain a", "Hysteresis (N·mm)",
         "Deviating cuts", "Verdict"),
        tuple(rows),
        "Batch summary. Peak force as mean ± SD across cuts; RMSE relative to the estimate's peak "
        "(press vs forward curve); gain a of measured = a·estimate + b; hysteresis: mean loop "
        "area per cycle. " + CV_NOTE,
        numeric=(1, 2, 3, 4, 5, 6), verdicts=(8,),
    )


def limits_text(p: ProfileSummary) -> str:
    """How the profile was judged, in one sentence ("" without limits)."""
    L = p.limits
    if L is None:
        return ""
    ref = "the estimate's forward curve" if L.reference == "estimate" else "the golden curve"
    return (f"Limits ({L.source}): ±max({pct(L.tolerance_rel, 0)}, {num(L.tolerance_n, 2, 'N')}) "
            f"around {ref}, at least {pct(L.min_inside, 0)} of the press curve (past the rest "
            f"position) inside. Verdict: {verdict(p.passed)}.")


def metrics_table(p: ProfileSummary) -> TableSpec:
    head = ("Metric",) + tuple(f"Cut {c.label}" for c in p.cuts) + ("Mean", "SD", "CV")
    rows = []
    for s in p.stats:
        unit = f" ({s.unit})" if s.unit else ""
        fmt = pct if s.key == "rmse_rel" else num
        rows.append((s.label + unit,) + tuple(fmt(v) for v in s.values)
                    + (fmt(s.mean), fmt(s.sd), pct(s.cv) if s.cv is not None else "—"))
    verdict_cols: tuple[int, ...] = ()
    if any(c.inside_fraction is not None for c in p.cuts):
        rows.append(("Inside tolerance band",) + tuple(pct(c.inside_fraction, 0) for c in p.cuts) + ("", "", ""))
        rows.append(("Verdict",) + tuple(verdict(c.passed) for c in p.cuts) + ("", "", ""))
    return TableSpec(head, tuple(rows),
                     f"Metrics of {p.name} per cut, with mean, SD and CV across cuts. Errors against "
                     "the estimate leave out the preload step at d = 0, shown on its own. " + CV_NOTE,
                     numeric=tuple(range(1, len(head))), verdicts=verdict_cols)


def extrema_table(p: ProfileSummary) -> TableSpec | None:
    rows = []
    jnd = None
    for c in p.cuts:
        if c.comparison is None:
            continue
        jnd = c.comparison.jnd
        for e in c.comparison.extrema:
            rows.append((c.label, e.kind, num(e.est_disp_mm, 2), num(e.est_force_n),
                         num(e.meas_disp_mm, 2), num(e.meas_force_n), num(e.disp_err_mm, 2),
                         num(e.force_err_n),
                         "—" if e.perceptible is None else ("yes" if e.perceptible else "no")))
    if not rows or jnd is None:
        return None
    return TableSpec(
        ("Cut", "Kind", "Est. d (mm)", "Est. F (N)", "Meas. d (mm)", "Meas. F (N)", "Δd (mm)",
         "ΔF (N)", "Perceptible"),
        tuple(rows),
        "Peaks and valleys of the estimate and the measured extremum each lines up with (within "
        f"1.5 mm; unmatched: —). Perceptible: |ΔF| above the JND (Weber fraction {pct(jnd.weber, 0)}, "
        f"floor {num(jnd.floor_n, 2, 'N')}).",
        numeric=(2, 3, 4, 5, 6, 7),
    )


def ranges_text(rs: Sequence[tuple[float, float]]) -> str:
    return ", ".join(f"{a:.1f}–{b:.1f}" for a, b in rs) or "none"


def hysteresis_table(p: ProfileSummary) -> TableSpec | None:
    rows = []
    for c in p.cuts:
        if c.comparison is None:
            continue
        loops = c.keypoints.hysteresis_cycles_nmm
        rows.append((c.label, num(c.metrics.get("hysteresis_nmm"), 2), str(len(loops)),
                     num(c.comparison.hysteresis_est_nmm, 2), ranges_text(c.comparison.sticking_meas_mm),
                     ranges_text(c.comparison.sticking_est_mm)))
    if not rows:
        return None
    return TableSpec(("Cut", "Hysteresis meas. (N·mm)", "Complete cycles", "Hysteresis est. (N·mm)",
                      "Sticking meas. (mm)", "Sticking est. (mm)"), tuple(rows),
                     "Hysteresis (measured: mean loop area ∮F dx of the complete cycles, on the "
                     "samples; estimated: area between the forward and reverse curves) and sticking "
                     "ranges, measured and estimated (see Methods).", numeric=(1, 2, 3))


def describe_mechanism(m: Any, est: Any = None) -> str:
    """The estimator's parameters in one line: sides, springs and the coefficients the estimate
    used (which a lab spring table may have set), travel, kerf."""
    sides = getattr(m, "sides", "single")
    if sides == "double":
        sides = "double-sided, symmetric" if getattr(m, "symmetric", False) else "double-sided"
    else:
        sides = "single-sided"
    k_side = getattr(est, "k_side_n_per_mm", None)
    k_base = getattr(est, "k_base_n_per_mm", None)
    side_k = f"k {k_side:.4f} N/mm" if k_side is not None else f"factor {m.side_factor:g}"
    base_k = f"k {k_base:.4f} N/mm" if k_base is not None else f"factor {m.base_factor:g}"
    parts = [sides, f"side spring T {m.side_thickness_mm:g} mm ({side_k})"]
    if getattr(m, "base_spring", True):
        parts.append(f"base spring W {m.base_width_mm:g} × T {m.base_thickness_mm:g} mm ({base_k}, "
                     f"preload {m.base_preload_mm:g} mm)")
    else:
        parts.append("no base spring")
    parts.append(f"travel {m.travel_mm:g} mm")
    if getattr(m, "kerf_mm", 0.0):
        parts.append(f"kerf {m.kerf_mm:g} mm")
    return ", ".join(parts)


def profile_meta(p: ProfileSummary) -> str:
    """The line under a profile's heading: cuts, mechanism, limits and verdict."""
    est = p.estimate
    meta = f"{p.n_cuts} cut(s)."
    if getattr(est, "name", None):
        meta += f" Mechanism: {est.name}"
        mech = getattr(est, "mechanism", None)
        meta += f" ({describe_mechanism(mech, est)})." if mech is not None else "."
    lim = limits_text(p)
    return f"{meta} {lim}" if lim else meta


def overlay_caption(p: ProfileSummary) -> str:
    est = p.estimate
    if est is None:
        return (f"{p.name}: measured cuts (press solid, release dashed) and their mean ± SD band; "
                "no profile in the run files, so no estimate.")
    return (f"{p.name}: measured cuts (press solid, release dashed; bin means on the estimator's "
            f"grid) over the built-in estimate ({est.mode} mode; forward solid black, reverse "
            "dashed) and the mean ± SD band of the cuts; below, each cut's press error against the "
            "forward estimate past the rest position: inside the grey band it is not perceptible (JND).")


def stroke_range(fit: Any) -> str:
    ks = [s.k_n_per_mm for s in fit.strokes]
    if not ks:
        return "—"
    return f"{len(ks)}: {min(ks):.4f}–{max(ks):.4f}"


def _dir_k(fit: Any, name: str) -> str:
    d = fit.direction(name)
    return "—" if d is None else f"{d.k_n_per_mm:.4f} ± {d.k_se_n_per_mm:.4f}"


def spring_table(fam: SpringFamily) -> TableSpec:
    rows = []
    for fit, info in zip(fam.fits, fam.infos):
        rows.append((fit.label, info.label if info else "",
                     f"{num(fit.k_n_per_mm, 4)} ± {num(fit.k_se_n_per_mm, 4)}",
                     _dir_k(fit, "press"), _dir_k(fit, "release"),
                     num(fit.r2, 5), num(fit.residual_rms_n, 4), num(fit.onset_mm, 3),
                     f"{num(fit.range_mm[0], 2)}–{num(fit.range_mm[1], 2)}",
                     num(fit.origin.k_n_per_mm, 4), num(fit.fea_slope_n_per_mm, 4),
                     num(fit.factor, 3), stroke_range(fit)))
    return TableSpec(
        ("Sample", "Variant", "k ± SE (N/mm)", "k press", "k release", "R²", "Resid. RMS (N)",
         "Onset (mm)", "Fit range (mm)", "k through origin", "FEA slope (N/mm)", "Factor",
         "k per stroke (N/mm)"),
        tuple(rows),
        "Spring coefficient per sample: press and release fitted on their own (k ± standard "
        "error) and pooled with equal weight per direction and density weights within each, so "
        "neither the hysteresis nor the sampling density biases k; automatic fit range, "
        "deflection zero at the fitted onset; the fit through the recorded zero (the paper's) "
        "beside it; factor = Σw·F_meas·F_sim / Σw·F_sim².",
        numeric=(2, 3, 4, 5, 6, 7, 9, 10, 11),
    )


def factor_table(fam: SpringFamily) -> TableSpec:
    s = fam.summary
    delta = None if s.factor_mean is None or s.paper_factor is None else s.factor_mean - s.paper_factor
    return TableSpec(
        ("Family", "Samples", "k mean (N/mm)", "k SD", "k CV", "Factor mean", "Factor SD",
         "Paper factor", "Paper SD", "Δ vs paper"),
        ((s.kind, str(s.n_samples), num(s.k_mean_n_per_mm, 4), num(s.k_sd_n_per_mm, 4), pct(s.k_cv),
          num(s.factor_mean, 3), num(s.factor_sd, 3), num(s.paper_factor, 2), num(s.paper_sd, 3),
          num(delta, 3)),),
        f"Correction factor of the {s.kind} springs beside the paper's (Shape-Haptics, CHI '22).",
        numeric=tuple(range(1, 10)),
    )


def methods_items(data: BatchData) -> list[tuple[str, str]]:
    """(lead, text) of each Methods item (the full text is docs/analysis.md)."""
    jnd = next((c.comparison.jnd for p in data.summary.profiles for c in p.cuts if c.comparison), None)
    w = pct(jnd.weber if jnd else 0.10, 0)
    floor = num(jnd.floor_n if jnd else 0.05, 2, "N")
    return [
        ("Zero and resampling.", "Displacement is measured from each run's rest position. Press "
         "and release samples are averaged in bins centred on the estimator's grid (0.2 mm); a bin "
         "without samples stays empty and is never interpolated."),
        ("Comparison.", "Press is compared with the estimate's forward curve, release with its "
         "reverse curve, over the filled bins past the rest position: RMSE (also relative to the "
         "estimate's peak), the largest error and where, and the line measured = a·estimate + b "
         "(a: gradient difference, b: parallel offset). The bin at d = 0 is left out: there the "
         "estimate steps up to the base spring's preload while the slider still rests on its stop; "
         "that difference is reported on its own (preload step at rest). Peaks and valleys "
         "(prominence ≥ 5 % of the force span) are paired within 1.5 mm."),
        ("Hysteresis", "is the loop area ∮F dx of each complete press/release cycle, integrated "
         "over the samples themselves in recording order (trapezoids; the loop closed from the "
         "last sample to the first), so it does not depend on the sampling density; the mean over "
         "the complete cycles is reported (N·mm). Sticking: predicted where the estimated reverse "
         "force is negative, measured where the release force turns negative, or vanishes while "
         "the press force does not."),
        ("Perceptibility.", f"A difference is perceptible when it exceeds the just-noticeable "
         f"difference for force: {w} of the reference force (Weber fraction), and at least {floor}."),
        ("Verdict.", "Without a limits file each cut is judged against the JND band around the "
         "estimate's forward curve: it passes when at least 90 % of its press curve (past the rest "
         "position) lies inside; a profile passes when every cut does. A limits file (station "
         "report --limits FILE, docs/reports.md) sets other bands or a golden curve per profile."),
        ("Cuts.", "Mean and SD (n − 1) across cuts per bin and per metric; " + CV_NOTE + " A cut is "
         "flagged as deviating when its distance to the mean of the other cuts exceeds three times "
         "their own spread and it differs from them perceptibly over at least 10 % of the stroke."),
        ("Springs.", "Press and release are fitted apart over the automatically chosen linear range "
         "(contact onset and stiffening end left out), each with the standard error of its slope; "
         "the pooled k weights both directions equally and each sample by the displacement it "
         "stands for, so neither the hysteresis nor the sampling density biases it. The deflection "
         "zero is at the fitted onset; the correction factor is Σw·F_meas·F_sim / Σw·F_sim² against "
         "the FEA slope of the variant."),
    ]


def run_files_text(runs: Sequence[Any]) -> str:
    return ", ".join(Path(r.path).name for r in runs)
