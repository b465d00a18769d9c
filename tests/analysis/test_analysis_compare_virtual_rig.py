"""Comparison of virtual-rig runs (real bench physics, calibration, segmentation, RunWriter)."""

import pytest

from station.bench._synth import synth_run
from station.reports.collect import compare_run
from station.storage import load_run
from station.workflow.demo import demo_plan


@pytest.fixture(scope="module")
def mechanism():
    return demo_plan().profile("A").build()


def test_peaks_and_valleys_line_up_on_a_nominal_cut(tmp_path, mechanism):
    path, truth = synth_run(tmp_path, sample="A", cut=1, mechanism=mechanism, seed=3, cycles=2)
    c = compare_run(load_run(path))
    assert c.press_metrics.coverage > 0.9
    assert c.extrema and c.extrema_matched == len(c.extrema)
    assert all(abs(e.disp_err_mm) <= 0.4 for e in c.extrema)
    assert c.press_metrics.rmse_rel < 0.06
    assert abs(c.zero_mm - truth["mount_offset_mm"]) < 0.1


def test_a_weak_spring_shows_as_gain_below_one(tmp_path, mechanism):
    nominal, _ = synth_run(tmp_path, sample="A", cut=1, mechanism=mechanism, seed=3, cycles=2,
                           side_factor=0.57, base_factor=0.49)
    weak, _ = synth_run(tmp_path, sample="A", cut=2, mechanism=mechanism, seed=3, cycles=2,
                        side_factor=0.40, base_factor=0.40)
    a = compare_run(load_run(nominal))
    b = compare_run(load_run(weak))
    assert b.press_metrics.gain < a.press_metrics.gain - 0.1
    assert b.peak_perceptible and b.perceptible
    assert b.press_metrics.rmse_n > 2 * a.press_metrics.rmse_n


def test_sticking_ranges_measured_match_the_prediction(tmp_path):
    """No base spring and a tall bump: the estimator predicts sticking; the rig shows it."""
    from station.model import generators
    from station.model.mechanism import Mechanism

    mech = Mechanism(left=generators.bump(height_mm=1.5), base_spring=False)
    path, _ = synth_run(tmp_path, sample="S", cut=1, mechanism=mech, seed=3, cycles=2)
    c = compare_run(load_run(path))
    predicted = sum(b - a for a, b in c.sticking_est_mm)
    measured = sum(b - a for a, b in c.sticking_meas_mm)
    assert predicted > 2.0
    assert c.sticking_overlap_mm > 0.8 * predicted
    assert measured < predicted + 1.0
