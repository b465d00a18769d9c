"""Hysteresis: the loop area ∮F dx of each complete cycle, whatever the sampling density.

Analytic loops (press g + h, release g − h, so the area is 2∫h dx) at 50, 500 and 5,000 samples
per stroke; the same number from the key points, the comparison, the batch summary, the
``station analyze`` command and every report table and CSV.
"""

import csv
import json

import numpy as np
import pytest
from analysis_synth import FakeEstimate

from station.cli import main
from station.model.batch import CutData, summarize_profile
from station.model.compare import compare_samples
from station.model.hysteresis import cycle_spans, hysteresis, loop_area_nmm
from station.model.keypoints import key_points
from station.storage import RunWriter
from station.storage.layout import empty_rows

TRAVEL_MM = 10.0
DENSITIES = (50, 500, 5000)


def g(x):
    return 0.2 * x + 0.8 * np.exp(-((x - 4.0) / 0.8) ** 2)


def h(x):
    return 0.05 + 0.1 * np.sin(np.pi * x / TRAVEL_MM)


#: 2 ∫0^L h dx
EXACT_NMM = 2 * (0.05 * TRAVEL_MM + 0.1 * 2 * TRAVEL_MM / np.pi)


def loops(n_per_stroke, cycles=3, unfinished=False):
    """Rest, then cycles of press (n samples), a dwell at the bottom, release, rest."""
    xs, fs, ds = [np.zeros(20)], [np.zeros(20)], [np.zeros(20, int)]
    for _ in range(cycles):
        up = np.linspace(0.0, TRAVEL_MM, n_per_stroke)
        down = up[::-1]
        xs += [up, np.full(5, TRAVEL_MM), down, np.zeros(10)]
        fs += [g(up) + h(up), np.full(5, g(TRAVEL_MM)), g(down) - h(down), np.zeros(10)]
        ds += [np.ones(up.size, int), np.zeros(5, int), -np.ones(up.size, int), np.zeros(10, int)]
    if unfinished:  # a last press and half a release: aborted, not a cycle
        up = np.linspace(0.0, TRAVEL_MM, n_per_stroke)
        half = up[::-1][: n_per_stroke // 2]
        xs += [up, half]
        fs += [g(up) + h(up), g(half) - 3 * h(half)]
        ds += [np.ones(up.size, int), -np.ones(half.size, int)]
    return np.concatenate(xs), np.concatenate(fs), np.concatenate(ds)


@pytest.mark.parametrize("n", DENSITIES)
def test_loop_area_matches_the_analytic_value_at_every_density(n):
    x, f, d = loops(n)
    kp = key_points(x, f, direction=d)
    assert len(kp.hysteresis_cycles_nmm) == 3
    for area in kp.hysteresis_cycles_nmm:
        assert area == pytest.approx(EXACT_NMM, rel=0.01)
    assert kp.hysteresis_nmm == pytest.approx(EXACT_NMM, rel=0.01)


def test_densities_agree_with_each_other_within_one_percent():
    values = [key_points(*loops(n)[:2], direction=loops(n)[2]).hysteresis_nmm for n in DENSITIES]
    assert max(values) / min(values) - 1 < 0.01, values


def test_an_unfinished_last_cycle_does_not_count():
    x, f, d = loops(500, cycles=2, unfinished=True)
    res = hysteresis(x, f, d)
    assert len(res.areas_nmm) == 2
    assert res.mean_nmm == pytest.approx(EXACT_NMM, rel=0.01)


def test_unlabelled_samples_are_one_cycle_to_the_deepest_point_and_back():
    up = np.linspace(0, TRAVEL_MM, 400)
    x = np.concatenate((up, up[::-1]))
    f = np.concatenate((g(up) + h(up), g(up[::-1]) - h(up[::-1])))
    assert cycle_spans(x, None) == ((0, x.size),)
    assert hysteresis(x, f).mean_nmm == pytest.approx(EXACT_NMM, rel=0.01)


def test_a_loop_with_no_width_has_no_area_and_a_square_has_its_own():
    x = np.array([0.0, 1.0, 2.0, 2.0, 1.0, 0.0])
    assert loop_area_nmm(x, 3 * x) == pytest.approx(0.0, abs=1e-12)
    square_x = np.array([0.0, 2.0, 2.0, 0.0])
    square_f = np.array([1.0, 1.0, 0.0, 0.0])
    assert loop_area_nmm(square_x, square_f) == pytest.approx(2.0)


@pytest.mark.parametrize("n", DENSITIES)
def test_key_points_comparison_and_batch_give_the_same_number(n):
    x, f, d = loops(n)
    grid = np.arange(0.0, TRAVEL_MM + 0.1, 0.2)
    est = FakeEstimate(grid, g(grid) + h(grid), g(grid) - h(grid))
    kp = key_points(x, f, direction=d)
    cmp = compare_samples(x, f, est, direction=d)
    summary = summarize_profile("P", [CutData("1", x, f, d, None, 1)], estimate=est)
    assert cmp.hysteresis_meas_nmm == kp.hysteresis_nmm
    assert summary.cuts[0].metrics["hysteresis_nmm"] == kp.hysteresis_nmm
    assert summary.cuts[0].comparison.hysteresis_meas_nmm == kp.hysteresis_nmm


def _write(runs_dir, n, cut):
    x, f, d = loops(n)
    rows = empty_rows(x.size)
    rows["time_s"] = np.arange(x.size) / 250.0
    rows["seq"] = np.arange(x.size)
    rows["disp_mm"] = x + 1.5
    rows["force_n"] = f
    rows["direction"] = d
    w = RunWriter.create(runs_dir, sample="loops", batch="h", cut=cut, source="test", durable=False)
    with w:
        w.append(rows)
    return w.path


def test_analyze_and_every_report_table_and_csv_say_the_same(tmp_path, capsys):
    paths = [_write(tmp_path / "runs", n, cut) for cut, n in enumerate(DENSITIES, start=1)]
    analyzed = []
    for p in paths:
        assert main(["analyze", str(p), "--json"]) == 0
        analyzed.append(json.loads(capsys.readouterr().out)["hysteresis_nmm"])
    for v in analyzed:
        assert v == pytest.approx(EXACT_NMM, rel=0.01)
    out = tmp_path / "report"
    assert main(["report", str(tmp_path / "runs" / "h"), "--out", str(out)]) == 0
    capsys.readouterr()
    with (out / "metrics.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["hysteresis_nmm"]) for r in rows] == pytest.approx(analyzed, rel=1e-5)
    with (out / "summary.csv").open(encoding="utf-8") as fh:
        (summary,) = list(csv.DictReader(fh))
    assert float(summary["hysteresis_mean_nmm"]) == pytest.approx(np.mean(analyzed), rel=1e-5)
    page = (out / "report.html").read_text(encoding="utf-8")
    assert f"{np.mean(analyzed):.2f}" in page
