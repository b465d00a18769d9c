"""The analysis steps of the bench workflow: compare a profile's cuts, write the report.

Thin functions over :mod:`station.model` and :mod:`station.reports` that take the batch as the
runner knows it (accepted and flagged cuts only: retaken recordings stay on disk but are not
part of the batch).
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from pathlib import Path

from station.errors import AnalysisError, StationError
from station.workflow.runner import BatchRunner


def estimate_for(mechanism):
    """The estimator's curve for a mechanism (sandbox mode, default parameters)."""
    from station.model.estimator import estimate

    return estimate(mechanism)


@lru_cache(maxsize=32)
def _estimate_cached(mech_json: str):
    import json

    from station.model.mechanism import Mechanism

    return estimate_for(Mechanism.from_dict(json.loads(mech_json)))


def cached_estimate(mechanism):
    """``estimate_for`` memoised on the mechanism's description (estimates are pure)."""
    import json

    return _estimate_cached(json.dumps(mechanism.to_dict(), sort_keys=True, default=str))


def profile_runs(runner: BatchRunner, label: str) -> list[tuple[int, Path, str]]:
    """(cut, run file, note) of the profile's accepted and flagged cuts."""
    out = []
    for step in runner.steps:
        rec = runner.record(step)
        if step.label == label and rec.finished and rec.run:
            out.append((step.cut, runner.batch_dir / rec.run, rec.note))
    return out


def compare_profile(runner: BatchRunner, label: str, limits=None):
    """The :class:`station.model.batch.ProfileSummary` of one profile's cuts vs its estimate,
    judged as the report judges it: by ``limits`` (:func:`station.model.batch.load_limits` of a
    limits file) or, for a profile they do not cover, by the default JND band."""
    from station.model.batch import CutData, limits_for, summarize_profile
    from station.storage.reader import load_run

    runs = profile_runs(runner, label)
    if not runs:
        raise AnalysisError(f"profile {label} has no accepted cuts yet; measure it first")
    spec = runner.plan.profile(label)
    mechanism = spec.build(runner.plan.base_dir)
    cuts = []
    unreadable = []
    for cut, path, _ in runs:
        try:
            data = load_run(path).data
        except StationError as exc:  # a damaged file: named, and the other cuts carry on
            unreadable.append(f"cut {cut} left out: {exc}")
            continue
        cuts.append(
            CutData(
                label=f"cut {cut}",
                disp_mm=data["disp_mm"].to_numpy(),
                force_n=data["force_n"].to_numpy(),
                direction=data["direction"].to_numpy(),
                contact=data["contact"].to_numpy() if "contact" in data else None,
                cut=cut,
            )
        )
    if not cuts:
        raise AnalysisError(f"profile {label}: no readable cut ({'; '.join(unreadable)})")
    summary = summarize_profile(spec.title, cuts, estimate=cached_estimate(mechanism),
                                limits=limits_for(spec.title, limits))
    return replace(summary, flags=(*unreadable, *summary.flags)) if unreadable else summary


def report_dir(runner_or_batch_dir) -> Path:
    batch_dir = getattr(runner_or_batch_dir, "batch_dir", runner_or_batch_dir)
    return Path(batch_dir) / "report"


def generate_report(batch_dir: str | Path, out_dir: str | Path | None = None) -> Path:
    """Write the batch's HTML report; returns the path of the report's main file."""
    from station.reports.build import build_report

    batch_dir = Path(batch_dir)
    out = Path(out_dir) if out_dir is not None else report_dir(batch_dir)
    return build_report(batch_dir, out).html.resolve()


def review_summary(run_path: str | Path, estimate=None) -> str:
    """One line for reviewing a fresh cut: samples, cycles, peak, status, and the fit to
    the estimate (RMSE, share of the peak, extrema matched) when there is one."""
    from station.errors import StationError
    from station.model.compare import compare_samples
    from station.storage.reader import load_run

    run = load_run(run_path)
    data = run.data
    force = data["force_n"].to_numpy()
    parts = [
        f"{len(data)} samples",
        f"{run.meta.get('cycles', '?')} cycles",
        f"peak {float(force.max()) if len(force) else float('nan'):.2f} N",
        run.status,
    ]
    if estimate is not None and len(data) > 10:
        try:
            cmp = compare_samples(
                data["disp_mm"].to_numpy(), force, estimate, direction=data["direction"].to_numpy()
            )
        except StationError:
            pass
        else:
            pm = cmp.press_metrics
            parts.append(f"RMSE {pm.rmse_n:.2f} N ({100 * pm.rmse_rel:.0f} %)")
            if cmp.extrema:
                parts.append(f"peaks {cmp.extrema_matched}/{len(cmp.extrema)} match")
    return " · ".join(parts)
