"""One definition per metric: the preload step, CVs near zero, spring fits that neither the
hysteresis nor the sampling density can bias, and ``station fit`` on a mechanism run."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from analysis_synth import FakeEstimate, bump_curve, stroke_samples

from station.cli import main
from station.model.batch import CutData, summarize_profile
from station.model.compare import compare_samples
from station.model.fit import density_weights, fit_line, fit_spring

sys.path.insert(0, str(Path(__file__).parent.parent / "reports"))
from report_runs import mechanism_batch  # noqa: E402


def preload_estimate():
    """An estimate that steps up to a 0.3 N preload at d = 0 (as a base spring does)."""
    d = np.round(np.arange(0, 10.0001, 0.2), 10)
    fwd, rev = bump_curve(d) + 0.1, bump_curve(d) - 0.1
    fwd[0] += 0.3
    rev[0] += 0.3
    return FakeEstimate(d, fwd, rev)


def test_the_preload_step_at_rest_is_reported_apart_not_as_the_max_error():
    x, f, d = stroke_samples(bump_curve, friction=0.1, offset_mm=2.0, cycles=2)
    c = compare_samples(x, f, preload_estimate(), direction=d)
    pm = c.press_metrics
    assert pm.max_err_at_mm > 0.0
    assert pm.max_err_n < 0.05  # the curve itself matches
    assert pm.preload_err_n == pytest.approx(-0.3, abs=0.1)
    assert c.to_dict()["press"]["preload_err_n"] == pm.preload_err_n
    assert pm.n_bins == np.count_nonzero(c.grid_mm > 0)


def test_no_cv_for_a_metric_whose_mean_is_within_its_sd_of_zero():
    est = preload_estimate()
    cuts = []
    for i, shift in enumerate((-0.02, 0.0, 0.025), start=1):
        x, f, d = stroke_samples(lambda u, s=shift: bump_curve(u) + s, friction=0.1, seed=i)
        cuts.append(CutData(str(i), x, f, d, None, i))
    summary = summarize_profile("P", cuts, estimate=est)
    stats = {s.key: s for s in summary.stats}
    offset = stats["offset_n"]
    assert abs(offset.mean) <= offset.sd
    assert offset.cv is None and offset.sd > 0
    peak = stats["peak_force_n"]
    assert peak.cv == pytest.approx(peak.sd / peak.mean)


def spring_run_samples(k=0.22, onset_mm=0.2, h_n=0.05, release_every=7):
    """Press sampled densely near the bottom (slow there), release evenly and 7× sparser;
    press is h above the line, release h below it (the material's hysteresis)."""
    u = np.linspace(0, 1, 2000)
    x_press = 0.5 + 4.0 * np.sqrt(u)  # denser towards 4.5 mm
    x_rel = np.linspace(4.5, 0.5, 2000)[::release_every]
    line = lambda x: k * (x - onset_mm)  # noqa: E731
    x = np.concatenate((x_press, x_rel))
    f = np.concatenate((line(x_press) + h_n, line(x_rel) - h_n))
    d = np.concatenate((np.ones(x_press.size, int), -np.ones(x_rel.size, int)))
    return x, f, d


def test_pooled_k_is_not_biased_by_hysteresis_or_sampling_density():
    x, f, d = spring_run_samples()
    fit = fit_spring(x, f, direction=d, fit_range_mm=(0.5, 4.5))
    assert fit.k_n_per_mm == pytest.approx(0.22, rel=1e-3)
    assert fit.onset_mm == pytest.approx(0.2, abs=0.01)
    press, release = fit.direction("press"), fit.direction("release")
    assert press.k_n_per_mm == pytest.approx(0.22, rel=1e-6)
    assert release.k_n_per_mm == pytest.approx(0.22, rel=1e-6)
    assert press.n_points > 5 * release.n_points
    # the plain pooled fit is biased by the dense press samples near the bottom
    naive = fit_line(x, f, through_origin=False)
    assert abs(naive.k_n_per_mm / 0.22 - 1) > 0.02
    assert set(fit.to_dict()["directions"]) == {"press", "release"}


def test_slope_standard_error_matches_the_scatter_of_repeated_fits():
    rng = np.random.default_rng(3)
    x = np.linspace(0.5, 4.5, 200)
    ks, ses = [], []
    for _ in range(200):
        y = 0.22 * x + rng.normal(0, 0.01, x.size)
        lf = fit_line(x, y, through_origin=False)
        ks.append(lf.k_n_per_mm)
        ses.append(lf.k_se_n_per_mm)
    assert np.mean(ses) == pytest.approx(np.std(ks, ddof=1), rel=0.15)


def test_density_weights_give_a_dwell_the_weight_of_one_place():
    x = np.concatenate((np.linspace(0, 1, 11), np.full(100, 1.0), np.linspace(1.1, 2, 10)))
    w = density_weights(x)
    assert w.sum() == pytest.approx(2.0)
    assert w[(x == 1.0)].sum() == pytest.approx(0.1)


def test_fit_refuses_a_mechanism_run_unless_asked_for_a_kind(tmp_path, capsys):
    run = mechanism_batch(tmp_path / "runs", samples=("A",), scales=(1.0,))[0]
    assert main(["fit", str(run)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mechanism run" in err[0] and "--kind" in err[0]
    assert main(["fit", str(run), "--kind", "side", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["kind"] == "side"
