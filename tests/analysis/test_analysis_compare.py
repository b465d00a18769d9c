"""Measured vs estimated on synthetic runs whose answer is known."""

import numpy as np
import pytest
from analysis_synth import FakeEstimate, bump_curve, stroke_samples

from station.errors import AnalysisError
from station.model.compare import JND, compare_samples, extrema


def test_identical_curves_compare_perfectly(synthetic_estimate):
    x, f, d = stroke_samples(bump_curve, friction=0.1, offset_mm=3.0, cycles=3)
    c = compare_samples(x, f, synthetic_estimate, direction=d)
    assert c.zero_mm == pytest.approx(3.0)
    assert c.press_metrics.rmse_n < 0.02
    assert c.press_metrics.gain == pytest.approx(1.0, abs=0.02)
    assert c.release_metrics.rmse_n < 0.02
    assert c.hysteresis_meas_nmm == pytest.approx(c.hysteresis_est_nmm, rel=0.05)
    assert c.hysteresis_est_nmm == pytest.approx(0.2 * 10, rel=1e-6)
    assert c.extrema_matched == len(c.extrema) == 2
    assert not c.perceptible
    assert all(abs(e.disp_err_mm) <= 0.2 for e in c.extrema)


def test_gain_and_offset_are_recovered(synthetic_estimate):
    x, f, d = stroke_samples(lambda u: 0.8 * (bump_curve(u) + 0.1) + 0.05 - 0.1)
    c = compare_samples(x, f, synthetic_estimate, direction=d)
    assert c.press_metrics.gain == pytest.approx(0.8, abs=0.02)
    assert c.press_metrics.offset_n == pytest.approx(0.05, abs=0.02)
    assert c.peak_perceptible  # 20 % weaker than predicted


def test_jnd_weber_fraction_and_floor():
    jnd = JND(weber=0.1, floor_n=0.05)
    assert not jnd.perceptible(0.09, 1.0)
    assert jnd.perceptible(0.11, 1.0)
    assert not jnd.perceptible(0.04, 0.1)  # under the floor
    assert jnd.perceptible(0.11, 1.0) and not JND(weber=0.2).perceptible(0.11, 1.0)
    with pytest.raises(AnalysisError):
        JND(weber=0.0)


def test_shifted_peak_is_located(synthetic_estimate):
    x, f, d = stroke_samples(lambda u: bump_curve(u - 0.6))
    c = compare_samples(x, f, synthetic_estimate, direction=d)
    peak = next(e for e in c.extrema if e.kind == "peak")
    assert peak.disp_err_mm == pytest.approx(0.6, abs=0.2)


def test_empty_bins_are_not_compared(synthetic_estimate):
    x, f, d = stroke_samples(bump_curve, travel=5.0)
    c = compare_samples(x, f, synthetic_estimate, direction=d)
    assert np.all(np.isnan(c.press.force_n[c.grid_mm > 5.2]))
    assert c.press_metrics.coverage < 0.6
    assert any("covers only" in w for w in c.warnings)


def test_sticking_measured_where_release_force_vanishes():
    dgrid = np.round(np.arange(0, 10.0001, 0.2), 10)
    rev = 0.3 * np.ones_like(dgrid)
    rev[(dgrid >= 3) & (dgrid <= 5)] = -0.1
    est = FakeEstimate(dgrid, 0.5 * np.ones_like(dgrid), rev, sticking_mm=((3.0, 5.0),))
    up = np.linspace(0, 10, 500)
    down = up[::-1]
    f_rel = np.where((down >= 3) & (down <= 5), 0.0, 0.3)
    x = np.concatenate([up, down])
    f = np.concatenate([0.5 * np.ones_like(up), f_rel])
    d = np.concatenate([np.ones_like(up), -np.ones_like(down)])
    c = compare_samples(x, f, est, direction=d)
    assert len(c.sticking_meas_mm) == 1
    a, b = c.sticking_meas_mm[0]
    assert a == pytest.approx(3.0, abs=0.21) and b == pytest.approx(5.0, abs=0.21)
    assert c.sticking_overlap_mm == pytest.approx(2.0, abs=0.4)


def test_extrema_ignore_noise():
    d = np.arange(0, 10, 0.2)
    f = bump_curve(d) + np.random.default_rng(3).normal(0, 0.005, d.size)
    kinds = [k for k, _, _ in extrema(d, f)]
    assert kinds == ["peak", "valley"]


def test_no_press_in_range_is_an_error(synthetic_estimate):
    x = np.array([50.0, 51, 52, 51, 50])
    with pytest.raises(AnalysisError):
        compare_samples(x, np.ones(5), synthetic_estimate, zero_mm=0.0)
