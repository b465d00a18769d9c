"""Spring fits and correction factors on synthetic data with known answers."""

import numpy as np
import pytest

from station.errors import AnalysisError
from station.model.fit import (
    auto_fit_range,
    correction_factor,
    fit_line,
    fit_spring,
    parse_fea_csv,
    summarize_factors,
)


def test_noiseless_line_through_origin_is_exact():
    x = np.linspace(0, 4, 50)
    fit = fit_line(x, 0.2226 * x, through_origin=True)
    assert fit.k_n_per_mm == pytest.approx(0.2226, rel=1e-12)
    assert fit.r2 == pytest.approx(1.0)
    assert fit.residual_rms_n == pytest.approx(0.0, abs=1e-12)
    assert fit.range_mm == (0.0, 4.0)


def test_intercept_fit_recovers_offset_and_origin_fit_is_biased():
    x = np.linspace(0.5, 4, 80)
    y = 0.3 * x + 0.1
    inter = fit_line(x, y, through_origin=False)
    assert inter.k_n_per_mm == pytest.approx(0.3)
    assert inter.intercept_n == pytest.approx(0.1)
    origin = fit_line(x, y, through_origin=True)
    assert origin.k_n_per_mm > 0.3 + 0.01
    assert origin.r2 < 1.0


def test_noisy_fit_within_tolerance():
    rng = np.random.default_rng(1)
    x = np.linspace(0, 4, 2000)
    y = 0.25 * x + rng.normal(0, 0.005, x.size)
    fit = fit_line(x, y)
    assert fit.k_n_per_mm == pytest.approx(0.25, rel=0.005)
    assert fit.residual_rms_n == pytest.approx(0.005, rel=0.1)
    assert fit.r2 > 0.999


def test_auto_range_drops_slack_onset_and_bottom_out():
    x = np.linspace(0, 6, 3000)
    # 0.5 mm of slack, linear to 5 mm, then a hard stop ten times stiffer
    y = np.where(x < 0.5, 0.0, 0.4 * (x - 0.5))
    y = np.where(x > 5.0, 0.4 * 4.5 + 4.0 * (x - 5.0), y)
    lo, hi = auto_fit_range(x, y)
    assert 0.5 <= lo <= 1.3  # windows under 5 % of the peak force count as onset
    assert 4.4 <= hi <= 5.0
    fit = fit_spring(x, y)
    assert fit.intercept.k_n_per_mm == pytest.approx(0.4, rel=1e-6)
    manual = fit_spring(x, y, fit_range_mm=(1.0, 3.0))
    assert manual.origin.range_mm[0] >= 1.0 and manual.origin.range_mm[1] <= 3.0


def test_correction_factor_formula():
    sim = np.array([1.0, 2.0, 3.0])
    meas = np.array([0.6, 1.1, 1.7])
    expected = (0.6 * 1 + 1.1 * 2 + 1.7 * 3) / (1 + 4 + 9)
    assert correction_factor(meas, sim) == pytest.approx(expected)
    assert correction_factor(0.57 * sim, sim) == pytest.approx(0.57)
    with pytest.raises(AnalysisError):
        correction_factor(meas, np.zeros(3))


def test_factor_from_table_slope_and_fea_csv_agree():
    x = np.linspace(0, 3, 300)
    y = 0.57 * 0.3905 * x
    by_slope = fit_spring(x, y, fea_slope_n_per_mm=0.3905)
    assert by_slope.factor == pytest.approx(0.57, abs=1e-9)
    csv_text = (
        "Static Stress study 1\n"
        "Step,Displacement (mm),Reaction Force (N)\n"
        + "".join(f"{i},{d:.3f},{-0.3905 * d:.6f}\n" for i, d in enumerate(np.linspace(0, 4, 9)))
    )
    fea = parse_fea_csv(csv_text)
    assert fea.slope_n_per_mm == pytest.approx(0.3905, rel=1e-5)
    by_csv = fit_spring(x, y, fea=fea)
    assert by_csv.factor == pytest.approx(0.57, abs=1e-4)


def test_fea_csv_units_and_errors():
    fea = parse_fea_csv("Displacement (m),Force (mN)\n0,0\n0.002,500\n0.004,1000\n")
    assert fea.disp_mm.tolist() == [0.0, 2.0, 4.0]
    assert fea.force_n.tolist() == [0.0, 0.5, 1.0]
    with pytest.raises(AnalysisError, match="header"):
        parse_fea_csv("a,b\n1,2\n")
    with pytest.raises(AnalysisError, match="unit"):
        parse_fea_csv("Displacement (furlong),Force (N)\n0,0\n1,1\n")


def test_fea_csv_with_semicolons_decimal_commas_and_tabs():
    fea = parse_fea_csv("Study 1;\nDisplacement [mm];Reaction Force [N]\n0;0\n1,5;-0,6\n3,0;-1,2\n")
    assert fea.disp_mm.tolist() == [0.0, 1.5, 3.0] and fea.force_n.tolist() == [0.0, 0.6, 1.2]
    fea = parse_fea_csv("Displacement (mm)\tReaction Force (N)\n0\t0\n2\t1\n")
    assert fea.slope_n_per_mm == pytest.approx(0.5)


def test_fea_range_must_cover_fit_range():
    fea = parse_fea_csv("Displacement (mm),Reaction Force (N)\n0,0\n0.5,0.2\n")
    x = np.linspace(0, 3, 100)
    with pytest.raises(AnalysisError, match="cover"):
        fit_spring(x, 0.2 * x, fea=fea)


def test_per_stroke_fits_and_family_summary():
    rng = np.random.default_rng(7)
    fits = []
    for true in (0.221, 0.225, 0.219):
        strokes = []
        for _ in range(3):
            x = np.linspace(0, 3, 400)
            strokes.append((x, true * x + rng.normal(0, 0.002, x.size)))
        x_all = np.concatenate([s[0] for s in strokes])
        y_all = np.concatenate([s[1] for s in strokes])
        fits.append(fit_spring(x_all, y_all, fea_slope_n_per_mm=0.3905, strokes=strokes))
    assert len(fits[0].strokes) == 3
    assert fits[0].strokes[0].k_n_per_mm == pytest.approx(0.221, rel=0.01)
    summary = summarize_factors("side", fits)
    factors = np.array([0.221, 0.225, 0.219]) / 0.3905
    assert summary.factor_mean == pytest.approx(factors.mean(), abs=2e-3)
    assert summary.factor_sd == pytest.approx(factors.std(ddof=1), abs=2e-3)
    assert summary.paper_factor == 0.57 and summary.paper_sd == 0.022


def test_too_few_points_is_an_analysis_error():
    with pytest.raises(AnalysisError):
        fit_line(np.array([1.0, 2.0]), np.array([1.0, 2.0]))


def spring_law(x, k, onset, toe=0.1, rated=3.0):
    """A spring as the virtual rig models one: a seating toe, linear, then stiffening."""
    delta = x - onset
    f = np.where(delta <= -toe / 2, 0.0,
                 np.where(delta < toe / 2, k * (delta + toe / 2) ** 2 / (2 * toe), k * delta))
    return f + k * 0.3 * np.maximum(delta - rated, 0.0) ** 2


def test_onset_zero_recovers_k_and_factor_despite_seating_and_stiffening():
    rng = np.random.default_rng(11)
    x = np.linspace(0, 4, 4000)
    true_k = 0.57 * 0.3905
    y = spring_law(x, true_k, onset=0.2) + rng.normal(0, 0.002, x.size)
    fit = fit_spring(x, y, fea_slope_n_per_mm=0.3905)
    assert fit.k_n_per_mm == pytest.approx(true_k, rel=0.01)
    assert fit.onset_mm == pytest.approx(0.2, abs=0.02)
    assert fit.factor == pytest.approx(0.57, abs=0.005)
    assert fit.range_mm[1] <= 3.4  # the stiffening end is left out
    recorded = fit_spring(x, y, zero="recorded")
    assert recorded.k_n_per_mm < 0.97 * true_k  # the paper's fit is biased by the seating
