"""Batch statistics, the deviating-cut rule and pass/fail limits."""

import json

import numpy as np
import pytest
from analysis_synth import bump_curve, stroke_samples

from station.errors import AnalysisError
from station.model.batch import CutData, Limits, find_deviations, load_limits, summarize_profile


def cuts_of(scales, noise=0.003):
    out = []
    for i, s in enumerate(scales):
        x, f, d = stroke_samples(lambda u, s=s: s * bump_curve(u), noise=noise, seed=i, cycles=2)
        out.append(CutData(f"P-{i + 1}", x, f, d, cut=i + 1))
    return out


def test_mean_curve_sd_band_and_metric_stats(synthetic_estimate):
    summary = summarize_profile("bump", cuts_of([0.98, 1.0, 1.02]), estimate=synthetic_estimate)
    assert summary.n_cuts == 3
    filled = np.isfinite(summary.press_mean_n)
    assert filled.sum() >= 45
    # mean of 0.98, 1.00, 1.02 x the curve (+ friction 0.1) and SD = 0.02 x the curve
    ref = bump_curve(summary.grid_mm) + 0.1
    assert np.nanmax(np.abs(summary.press_mean_n - ref)) < 0.02
    assert np.nanmedian(summary.press_sd_n / bump_curve(summary.grid_mm)) == pytest.approx(0.02, abs=0.005)
    peak = next(s for s in summary.stats if s.key == "peak_force_n")
    assert len(peak.values) == 3 and peak.sd > 0 and peak.cv == pytest.approx(peak.sd / peak.mean)
    assert summary.deviations == ()


def test_a_deviating_cut_is_flagged_with_a_suggestion(synthetic_estimate):
    summary = summarize_profile("bump", cuts_of([1.0, 1.01, 0.7]), estimate=synthetic_estimate)
    assert [d.label for d in summary.deviations] == ["P-3"]
    msg = summary.deviations[0].message
    assert "re-cut" in msg and "inspect" in msg
    assert any("P-3" in f for f in summary.flags)


def test_deviation_rule_needs_three_cuts_and_a_real_difference():
    base = np.linspace(1, 2, 40)
    assert find_deviations(["a", "b"], np.vstack([base, 2 * base]), [{}, {}]) == ()
    # all three differ a little, none more than 5 % of peak: nothing flagged
    rows = np.vstack([base, base * 1.01, base * 1.03])
    assert find_deviations(["a", "b", "c"], rows, [{}, {}, {}]) == ()


def test_pass_fail_limits_around_the_estimate(synthetic_estimate):
    limits = Limits(tolerance_rel=0.1, tolerance_n=0.02)
    ok = summarize_profile("bump", cuts_of([1.0, 1.01, 0.99]), estimate=synthetic_estimate, limits=limits)
    assert ok.passed is True and all(c.passed for c in ok.cuts)
    bad = summarize_profile("bump", cuts_of([1.0, 1.01, 0.8]), estimate=synthetic_estimate, limits=limits)
    assert bad.passed is False
    assert [c.passed for c in bad.cuts] == [True, True, False]
    assert any("FAILS" in f for f in bad.flags)


def test_golden_curve_limits_without_an_estimate(tmp_path):
    d = np.linspace(0, 10, 51)
    golden = [[float(a), float(b)] for a, b in zip(d, bump_curve(d) + 0.1)]
    path = tmp_path / "limits.json"
    path.write_text(json.dumps({"default": {"tolerance_rel": 0.1}, "profiles": {"bump": {"golden": golden}}}))
    limits = load_limits(path)
    assert limits["*"].reference == "estimate" and limits["bump"].reference == "golden"
    summary = summarize_profile("bump", cuts_of([1.0, 1.0, 1.0]), limits=limits["bump"])
    assert summary.passed is True


def test_bad_limits_are_one_line_errors(tmp_path):
    p = tmp_path / "l.json"
    p.write_text("{nope")
    with pytest.raises(AnalysisError, match="not valid JSON"):
        load_limits(p)
    p.write_text(json.dumps({"default": {"tolerance": 1}}))
    with pytest.raises(AnalysisError, match="unknown keys"):
        load_limits(p)
    with pytest.raises(AnalysisError):
        Limits(reference="golden")


def test_a_cut_with_too_much_kerf_on_the_virtual_rig_is_flagged(tmp_path):
    """Real virtual-rig physics: the third cut has 0.35 mm of kerf and a weak side spring."""
    from station.bench._synth import synth_run
    from station.reports.collect import collect_batch
    from station.workflow.demo import demo_plan

    mech = demo_plan().profile("A").build()
    for cut in (1, 2):
        synth_run(tmp_path, sample="A", cut=cut, batch="dev", mechanism=mech, seed=2, cycles=2)
    synth_run(tmp_path, sample="A", cut=3, batch="dev", mechanism=mech, seed=2, cycles=2,
              kerf_mm=0.35, side_factor=0.50)
    summary = collect_batch(tmp_path / "dev").summary.profiles[0]
    assert [d.label for d in summary.deviations] == ["3"]
