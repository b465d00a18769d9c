"""From run files to analyses: the glue between :mod:`station.storage` and :mod:`station.model`.

The CLI commands (``analyze``, ``fit``, ``compare``, ``report``) and the report builder use
these functions, so a run is read and interpreted the same way everywhere:

- :func:`run_arrays` takes a run's columns as NumPy arrays;
- :func:`spring_info` tells whether a run is a spring characterization and which spring;
- :func:`analyze_run`, :func:`fit_runs`, :func:`compare_run` run one analysis;
- :func:`collect_batch` reads a batch folder and analyses all of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from station.errors import AnalysisError, ReportError, StationError
from station.model.batch import BatchSummary, CutData, Limits, limits_for, summarize_profile
from station.model.compare import JND, Comparison, compare_samples
from station.model.curves import direction_masks
from station.model.fit import FactorSummary, FEACurve, SpringFit, fit_spring, summarize_factors
from station.model.keypoints import KeyPoints, key_points

SPRING_RIGS = {"side-spring": "side", "base-spring": "base"}


@dataclass(frozen=True)
class RunArrays:
    """A run's columns as arrays (displacement mm, force N, labels)."""

    disp_mm: np.ndarray
    force_n: np.ndarray
    direction: np.ndarray | None
    contact: np.ndarray | None
    stroke: np.ndarray | None


def run_arrays(run: Any) -> RunArrays:
    """Columns of a loaded run; a contact column is kept only if the run says it has one."""
    df = run.data
    if len(df) == 0:
        raise AnalysisError(f"{Path(run.path).name}: the run holds no samples")

    def col(name: str) -> np.ndarray | None:
        return df[name].to_numpy() if name in df.columns else None

    has_contact = bool(run.meta.get("has_contact", True))
    return RunArrays(
        disp_mm=df["disp_mm"].to_numpy(dtype=float),
        force_n=df["force_n"].to_numpy(dtype=float),
        direction=col("direction"),
        contact=col("contact") if has_contact else None,
        stroke=col("stroke"),
    )


def run_label(run: Any) -> str:
    """"<sample> cut <N>" (or the file name when the run has no sample name)."""
    sample = str(run.meta.get("sample") or Path(run.path).stem)
    cut = run.meta.get("cut")
    return f"{sample} cut {cut}" if cut not in (None, "", 0) else sample


def load_runs(paths: Sequence[str | Path], *, skipped: list[str] | None = None) -> list[Any]:
    """Load run files; a missing file or a file that is not a run is a one-line error.

    With a ``skipped`` list, a file that cannot be read is appended to it as one line (which
    file, what is wrong) and the others load; only when none loads is the first one raised.
    """
    from station.storage import load_run

    runs, errors = [], []
    for p in paths:
        path = Path(p)
        try:
            if not path.exists():
                raise AnalysisError(f"no such run file: {path}")
            if path.is_dir():
                raise AnalysisError(f"{path} is a folder, not a run file")
            runs.append(load_run(path))
        except StationError as exc:
            if skipped is None:
                raise
            errors.append(exc)
            skipped.append(_named(path, exc))
    if errors and not runs:
        raise errors[0]
    return runs


def _named(path: Path, exc: Exception) -> str:
    """``exc`` as one line that names ``path`` (once)."""
    text = str(exc)
    return text if path.name in text else f"{path.name}: {text}"


# -------------------------------------------------------------------------------------------
# key points


def analyze_run(run: Any) -> KeyPoints:
    """Key points of one run (works for imported runs without profile or mechanism)."""
    a = run_arrays(run)
    return key_points(a.disp_mm, a.force_n, direction=a.direction, contact=a.contact)


# -------------------------------------------------------------------------------------------
# springs


@dataclass(frozen=True)
class SpringInfo:
    """Which spring a run characterizes."""

    kind: str
    """"side" or "base"."""
    variant: str
    """e.g. "T 1.2 mm" or "W 20 × T 1.4 mm" (see ``label`` for display)."""
    fea_slope_n_per_mm: float | None
    spec: Mapping[str, Any] = field(default_factory=dict)
    """The variant's dimensions (``thickness_mm``, and ``width_mm`` for a base spring)."""
    assumed: bool = False
    """True when the run does not name its variant and the station's default is assumed."""

    @property
    def label(self) -> str:
        return f"{self.variant} (assumed)" if self.assumed else self.variant


#: The station's default springs (those of a default Mechanism and of the virtual rig).
DEFAULT_SIDE_THICKNESS_MM = 1.2
DEFAULT_BASE_MM = (20.0, 1.4)


def spring_info(run: Any, kind: str | None = None) -> SpringInfo | None:
    """The spring under test: from the run's ``spring`` metadata, its mechanism or its rig
    name, with the FEA slope from the metadata or the paper's tables. A run that names no
    variant is taken to hold the station's default spring of its kind (``assumed``). None for
    a mechanism run, unless ``kind`` asks for a spring reading."""
    spec = dict(run.spring or {})
    rig = str(run.meta.get("rig") or "")
    k = kind or spec.get("kind") or spec.get("spring_kind") or SPRING_RIGS.get(rig)
    if k is None:
        return None
    if k not in ("side", "base"):
        raise AnalysisError(f"unknown spring kind {k!r} (use side or base)")
    mech = getattr(run, "mechanism", None)
    t, w = spec.get("thickness_mm"), spec.get("width_mm")
    if k == "side":
        t = t if t is not None else getattr(mech, "side_thickness_mm", None)
        assumed = t is None
        t = float(DEFAULT_SIDE_THICKNESS_MM if t is None else t)
        dims = {"thickness_mm": t}
        variant = f"T {t:g} mm"
    else:
        t = t if t is not None else getattr(mech, "base_thickness_mm", None)
        w = w if w is not None else getattr(mech, "base_width_mm", None)
        assumed = t is None or w is None
        w = float(DEFAULT_BASE_MM[0] if w is None else w)
        t = float(DEFAULT_BASE_MM[1] if t is None else t)
        dims = {"width_mm": w, "thickness_mm": t}
        variant = f"W {w:g} × T {t:g} mm"
    fea = None if assumed else spec.get("fea_slope_n_per_mm")
    if fea is None:
        from station.model import springs

        try:
            fea = springs.side_fea_slope(t) if k == "side" else springs.base_fea_slope(w, t)
        except StationError:
            fea = None
    return SpringInfo(k, variant, None if fea is None else float(fea), {**spec, "kind": k, **dims}, assumed)


def cycle_bounds(a: RunArrays, *, min_span: float = 0.5) -> list[tuple[int, int]]:
    """Sample index ranges [start, end) of the press/release cycles of a run.

    A cycle starts with a press stroke that covers at least ``min_span`` of the run's
    displacement span (short strokes from a hand's tremor at a dwell are not cycles) and
    lasts until the next one starts.
    """
    if a.stroke is None or a.direction is None:
        return []
    press = a.direction == 1
    span = float(np.nanmax(a.disp_mm) - np.nanmin(a.disp_mm)) if a.disp_mm.size else 0.0
    starts = []
    for s in np.unique(a.stroke[press]):
        idx = np.flatnonzero(press & (a.stroke == s))
        d = a.disp_mm[idx]
        if idx.size and span > 0 and float(np.nanmax(d) - np.nanmin(d)) >= min_span * span:
            starts.append(int(idx[0]))
    starts.sort()
    ends = starts[1:] + [a.disp_mm.size]
    return list(zip(starts, ends))


def spring_samples(run: Any, which: str = "both") -> tuple[np.ndarray, np.ndarray, list[tuple[np.ndarray, ...]], np.ndarray]:
    """Samples for a spring fit: all loading and unloading samples (``which="both"``), or only
    ``press`` / ``release``; per stroke (displacement, force, direction); and the direction of
    each sample (+1 press, -1 release), which the fit uses to weight both directions alike."""
    a = run_arrays(run)
    press, release = direction_masks(a.disp_mm, a.direction)
    sel = {"both": press | release, "press": press, "release": release}[which]
    labels = np.where(press, 1, np.where(release, -1, 0)).astype(np.int8)
    x, y, d = a.disp_mm[sel], a.force_n[sel], labels[sel]
    strokes = []
    for lo, hi in cycle_bounds(a):
        m = sel.copy()
        m[:lo] = False
        m[hi:] = False
        if np.count_nonzero(m) >= 10:
            strokes.append((a.disp_mm[m], a.force_n[m], labels[m]))
    ok = np.isfinite(x) & np.isfinite(y)
    return x[ok], y[ok], strokes, d[ok]


def fit_run(run: Any, *, kind: str | None = None, fea: FEACurve | None = None,
            fea_slope_n_per_mm: float | None = None, fit_range_mm: tuple[float, float] | None = None,
            which: str = "both", zero: str = "onset", use_table: bool = True) -> tuple[SpringFit, SpringInfo | None]:
    """Fit one spring run. Without ``fea``/``fea_slope_n_per_mm`` the FEA slope of the spring
    named in the run (paper table) gives the correction factor, when ``use_table``.

    A run that is a mechanism (it stores a profile or mechanism, or was recorded on the station's
    mechanism rig; imports name no rig) is refused unless ``kind`` says which spring it is to be read as: its curve
    is the profile's, and a line through it means nothing."""
    info = spring_info(run, kind)
    if info is None:
        rig = str(run.meta.get("rig") or "")
        imported = str(run.meta.get("source") or "").startswith("import:")
        if getattr(run, "mechanism", None) is not None or (rig == "mechanism" and not imported):
            raise AnalysisError(
                f"{Path(run.path).name} is a mechanism run (rig {rig or '?'}"
                + (f", profile {run.mechanism.label}" if getattr(run, "mechanism", None) is not None
                   and getattr(run.mechanism, "label", None) else "")
                + "), not a spring run; fit spring runs, or give --kind side|base to read it as one")
        # a run of neither a mechanism nor a named spring (an import), fitted as a spring: the
        # side spring is the station's default specimen (marked assumed, like an unnamed variant)
        side = spring_info(run, "side")
        info = None if side is None else replace(side, assumed=True)
    x, y, strokes, dirn = spring_samples(run, which)
    if fea is None and fea_slope_n_per_mm is None and use_table and info is not None:
        fea_slope_n_per_mm = info.fea_slope_n_per_mm
    try:
        fit = fit_spring(x, y, label=run_label(run), fit_range_mm=fit_range_mm, fea=fea,
                         fea_slope_n_per_mm=fea_slope_n_per_mm, zero=zero, strokes=strokes,
                         direction=dirn if which == "both" else None)
    except AnalysisError as exc:
        raise AnalysisError(f"{Path(run.path).name}: {exc}") from exc
    return fit, info


# -------------------------------------------------------------------------------------------
# comparison


def mechanism_of(run: Any, profile_path: str | Path | None = None) -> Any:
    """The run's own Mechanism, with its left profile replaced by ``profile_path`` if given.

    A run without a mechanism and no ``--profile`` cannot be compared: AnalysisError.
    """
    mech = getattr(run, "mechanism", None)
    if profile_path is not None:
        from dataclasses import replace

        from station.model.mechanism import Mechanism
        from station.model.profile import load_profile

        prof = load_profile(profile_path)
        mech = Mechanism(left=prof) if mech is None else replace(mech, left=prof)
    if mech is None:
        raise AnalysisError(
            f"{Path(run.path).name} has no profile or mechanism to estimate; "
            "give one with --profile FILE"
        )
    return mech


def estimate_of(mech: Any, *, mode: str = "sandbox", table: Any = None) -> Any:
    """The built-in estimate of a mechanism, on the estimator's default grid."""
    from station.model.estimator import estimate

    return estimate(mech, mode=mode, table=table)


def compare_run(run: Any, *, profile_path: str | Path | None = None, mode: str = "sandbox",
                jnd: JND | None = None, estimate: Any = None, table: Any = None) -> Comparison:
    """Compare one run with the estimate of its own mechanism (or of ``profile_path``)."""
    if estimate is None:
        estimate = estimate_of(mechanism_of(run, profile_path), mode=mode, table=table)
    a = run_arrays(run)
    try:
        return compare_samples(a.disp_mm, a.force_n, estimate, direction=a.direction,
                               name=run_label(run), jnd=jnd)
    except AnalysisError as exc:
        raise AnalysisError(f"{Path(run.path).name}: {exc}") from exc


# -------------------------------------------------------------------------------------------
# batches


@dataclass(frozen=True)
class SpringFamily:
    """The spring characterization of one family (side or base) in a batch."""

    kind: str
    runs: tuple[Any, ...]
    fits: tuple[SpringFit, ...]
    infos: tuple[SpringInfo | None, ...]
    summary: FactorSummary
    samples: tuple[tuple[str, np.ndarray, np.ndarray, SpringFit], ...]


@dataclass(frozen=True)
class BatchData:
    """A batch folder, read and analysed."""

    folder: Path
    name: str
    runs: tuple[Any, ...]
    summary: BatchSummary
    mechanisms: Mapping[str, Any]
    profile_runs: Mapping[str, tuple[Any, ...]]
    springs: tuple[SpringFamily, ...]
    skipped: tuple[str, ...]
    """Files that could not be read or analysed, each with the reason."""
    estimator: str = ""
    """How the estimates were made (mode and spring table), for the provenance."""
    unreadable: tuple[str, ...] = ()
    """The files of :attr:`skipped` that are not readable runs (damaged, truncated, foreign)."""


def _profile_key(run: Any) -> str:
    return str(run.meta.get("sample") or run.meta.get("profile_name") or Path(run.path).stem)


def _cut_no(run: Any) -> int | None:
    try:
        return int(run.meta.get("cut"))
    except (TypeError, ValueError):
        return None


def resolve_limits(limits: Mapping[str, Limits] | None) -> Mapping[str, Limits] | None:
    """Limits whose golden curve is a run file get that run's mean press curve (mm from rest,
    0.1 mm bins); an unreadable golden run is an AnalysisError naming it."""
    if not limits:
        return limits
    out = {}
    for name, lim in limits.items():
        if lim.golden_run is not None and len(lim.golden_d_mm) < 2:
            try:
                kp = analyze_run(load_runs([lim.golden_run])[0])
            except StationError as exc:
                raise AnalysisError(f"limits for {name}: golden run {lim.golden_run}: {exc}") from exc
            curve = kp.press_curve
            if curve is None or np.count_nonzero(curve.filled) < 2:
                raise AnalysisError(f"limits for {name}: golden run {lim.golden_run} has no press curve")
            ok = curve.filled
            lim = replace(lim, golden_d_mm=tuple(curve.d_mm[ok]), golden_force_n=tuple(curve.force_n[ok]))
        out[name] = lim
    return out


def collect_batch(
    folder: str | Path,
    *,
    limits: Mapping[str, Limits] | None = None,
    jnd: JND | None = None,
    mode: str = "sandbox",
    table: Any = None,
) -> BatchData:
    """Read every run in ``folder`` (``*.h5``, not recursive) and analyse the batch.

    ``table`` is a lab-calibrated SpringTable for the estimates (default: the paper's).
    ``limits`` maps profile names (``"*"``: every other) to pass/fail limits; a profile that
    they do not cover is judged by :func:`~station.model.batch.default_limits` (the JND band; see
    :func:`~station.model.batch.limits_for`).

    Mechanism runs are grouped by sample name (one profile, its cuts); spring runs by family.
    Unreadable files are skipped with their reason; an empty folder is a ReportError.
    """
    from station.storage import load_run

    root = Path(folder)
    if not root.exists():
        raise ReportError(f"no such batch folder: {root}")
    limits = resolve_limits(limits)
    if not root.is_dir():
        raise ReportError(f"{root} is not a folder (give the batch folder, e.g. runs/demo)")
    files = sorted(p for p in root.glob("*.h5") if not p.name.startswith("."))
    runs, skipped = [], []
    for p in files:
        try:
            runs.append(load_run(p))
        except StationError as exc:
            skipped.append(_named(p, exc))
    unreadable = tuple(skipped)
    if not runs:
        batches = sorted(d.name for d in root.iterdir() if d.is_dir() and any(d.glob("*.h5")))
        hint = f"; its sub-folders are batches: {', '.join(batches[:8])}" if batches else ""
        raise ReportError(f"{root} holds no readable run files (*.h5){hint}")

    groups: dict[str, list[Any]] = {}
    spring_groups: dict[str, list[Any]] = {}
    for r in runs:
        info = spring_info(r)
        if info is not None and r.meta.get("rig") in SPRING_RIGS:
            spring_groups.setdefault(info.kind, []).append(r)
        else:
            groups.setdefault(_profile_key(r), []).append(r)

    decisions = batch_decisions(root)
    profiles, mechanisms, profile_runs = [], {}, {}
    for name in sorted(groups):
        members = sorted(groups[name], key=lambda r: (_cut_no(r) or 0, str(r.meta.get("start_time", ""))))
        labels = _unique_labels(members)
        # Only good cuts count: a run that did not end "ok" is in the statistics only when the
        # batch kept it by an explicit override; otherwise it is left out, with a note.
        left_out = tuple(
            _left_out_note(r, lab) for r, lab in zip(members, labels)
            if not _counts(r, decisions.get(Path(r.path).name))
        )
        kept = [(r, lab) for r, lab in zip(members, labels) if _counts(r, decisions.get(Path(r.path).name))]
        if not kept:
            skipped.append(f"{name}: not analysed: no cut whose run ended ok or was kept by an override ("
                           + "; ".join(left_out) + ")")
            continue
        members, labels = [r for r, _ in kept], [lab for _, lab in kept]
        cuts = []
        for r, lab in zip(members, labels):
            a = run_arrays(r)
            cuts.append(CutData(lab, a.disp_mm, a.force_n, a.direction, a.contact, _cut_no(r)))
        mech = next((r.mechanism for r in members if getattr(r, "mechanism", None) is not None), None)
        est = None
        if mech is not None:
            try:
                est = estimate_of(mech, mode=mode, table=table)
            except StationError as exc:
                skipped.append(f"{name}: no estimate ({exc})")
        lim = limits_for(name, limits, jnd)
        try:
            summary = summarize_profile(name, cuts, estimate=est, limits=lim, jnd=jnd)
        except StationError as exc:
            skipped.append(f"{name}: not analysed ({exc})")
            continue
        notes = tuple(_run_flags(r, lab, decisions.get(Path(r.path).name))
                      for r, lab in zip(members, labels)) + left_out
        if mech is not None:
            ref = _mech_key(mech)
            odd = [lab for r, lab in zip(members, labels)
                   if getattr(r, "mechanism", None) is not None and _mech_key(r.mechanism) != ref]
            if odd:
                notes += (f"cut(s) {', '.join(odd)} were recorded with a different mechanism than cut "
                          f"{labels[0]}; all are compared with cut {labels[0]}'s",)
        profiles.append(replace(summary, flags=tuple(n for n in notes if n) + summary.flags))
        mechanisms[name] = mech
        profile_runs[name] = tuple(members)

    families = []
    for kind in ("side", "base"):
        members = spring_groups.get(kind)
        if not members:
            continue
        fits, infos, samples, ok_runs = [], [], [], []
        for r in members:
            try:
                fit, info = fit_run(r, kind=kind)
            except StationError as exc:
                skipped.append(f"{Path(r.path).name}: not fitted ({exc})")
                continue
            x, y, _, _ = spring_samples(r)
            fits.append(fit)
            infos.append(info)
            ok_runs.append(r)
            samples.append((fit.label, x, y, fit))
        if fits:
            families.append(SpringFamily(kind, tuple(ok_runs), tuple(fits), tuple(infos),
                                         summarize_factors(kind, fits), tuple(samples)))

    batch_name = str(runs[0].meta.get("batch") or root.name)
    return BatchData(
        folder=root,
        name=batch_name,
        runs=tuple(runs),
        summary=BatchSummary(batch_name, tuple(profiles)),
        mechanisms=mechanisms,
        profile_runs=profile_runs,
        springs=tuple(families),
        skipped=tuple(skipped),
        unreadable=unreadable,
        estimator=f"built-in estimator, {mode} mode; spring coefficients: "
        + ("paper Tables 1-2" if table is None else
           f"{getattr(table, 'source', 'lab')} table"
           + (f" of {table.date}" if getattr(table, "date", None) else "")
           + (f" ({table.notes})" if getattr(table, "notes", "") else "")),
    )


def _mech_key(mech: Any) -> str:
    import json

    try:
        return json.dumps(mech.to_dict(), sort_keys=True, default=str)
    except (AttributeError, TypeError, ValueError):
        return repr(mech)


#: the batch's decisions, kept beside its run files by the app's batch workflow
BATCH_STATE_FILE = "batch-state.json"


@dataclass(frozen=True)
class CutDecision:
    """What the batch decided about one run file (from ``batch-state.json``)."""

    status: str
    """"accepted", "flagged", "recorded" (not reviewed yet), ..."""
    override_reason: str = ""
    override_by: str = ""
    override_at: str = ""
    override_run_status: str = ""

    @property
    def overridden(self) -> bool:
        return self.status in ("accepted", "flagged") and bool(self.override_reason.strip())


def batch_decisions(folder: str | Path) -> dict[str, CutDecision]:
    """Run file name -> the batch's decision about it, from the folder's batch state (empty
    for a folder without one, e.g. runs recorded with ``station acquire``, or an unreadable one)."""
    import json

    try:
        state = json.loads((Path(folder) / BATCH_STATE_FILE).read_text(encoding="utf-8"))
        steps = dict(state.get("steps") or {})
    except (OSError, ValueError, TypeError, AttributeError):
        return {}
    found = {}
    for rec in steps.values():
        if not isinstance(rec, dict) or not rec.get("run"):
            continue
        ov = rec.get("override") if isinstance(rec.get("override"), dict) else {}
        found[Path(str(rec["run"])).name] = CutDecision(
            str(rec.get("status", "")), str(ov.get("reason", "")), str(ov.get("by", "")),
            str(ov.get("at", "")), str(ov.get("run_status", "")))
    return found


def _run_status(run: Any) -> tuple[str, str]:
    return str(run.meta.get("status") or ""), str(run.meta.get("status_reason") or "")


def _counts(run: Any, decision: CutDecision | None) -> bool:
    """A cut counts in the statistics when its run ended "ok" (or stores no status: an
    import), or when the batch kept it by an override."""
    status, _ = _run_status(run)
    return status in ("", "ok") or (decision is not None and decision.overridden)


def _status_text(run: Any) -> str:
    status, reason = _run_status(run)
    return f"run status {status}" + (f" ({reason})" if reason else "")


def _left_out_note(run: Any, label: str) -> str:
    return (f"cut {label}: {_status_text(run)}: left out of the statistics (only good cuts count; "
            "no override keeps it)")


def _override_text(d: CutDecision) -> str:
    who = " ".join(x for x in (f"by {d.override_by}" if d.override_by else "",
                               f"at {d.override_at}" if d.override_at else "") if x)
    return f'kept by override: "{d.override_reason.strip()}"' + (f" ({who})" if who else "")


def _run_flags(run: Any, label: str, decision: CutDecision | None = None) -> str:
    """What the run file itself says a reader should know: a status other than ok (and the
    batch's override that kept it), an operator's flag or note."""
    parts = []
    status, _ = _run_status(run)
    if status and status != "ok":
        parts.append(_status_text(run) + (f", {_override_text(decision)}, counted in the statistics"
                                          if decision is not None and decision.overridden else ""))
    if run.meta.get("flagged"):
        parts.append("flagged by the operator")
    note = str(run.meta.get("note") or "").strip()
    if note:
        parts.append(f"note: {note}")
    return f"cut {label}: " + "; ".join(parts) if parts else ""


def _unique_labels(members: Sequence[Any]) -> list[str]:
    labels, seen = [], {}
    for i, r in enumerate(members):
        c = _cut_no(r)
        lab = str(c) if c is not None else str(i + 1)
        if lab in seen:
            seen[lab] += 1
            lab = f"{lab}.{seen[lab]}"
        else:
            seen[lab] = 1
        labels.append(lab)
    return labels


def finite_or_none(x: Any) -> Any:
    """JSON-safe number: NaN and inf become None; NumPy scalars become Python ones."""
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_or_none(v) for v in x]
    return x
