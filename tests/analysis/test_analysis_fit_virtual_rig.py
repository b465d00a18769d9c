"""Fits on virtual-rig spring runs recover the simulator's truth (3 samples per variant).

The runs are made from the virtual rig's bench physics and sensor models, converted to ADC
counts, calibrated, tared and segmented with the station's own code and stored with the real
RunWriter (station.bench._synth), then read back with load_run.
"""

import numpy as np
import pytest

from station.bench._synth import synth_run
from station.model.fit import summarize_factors
from station.reports.collect import fit_run
from station.storage import load_run

VARIANTS = [
    ("side-spring", {"side_thickness_mm": 1.0}),
    ("side-spring", {"side_thickness_mm": 1.2}),
    ("side-spring", {"side_thickness_mm": 2.5}),
    ("base-spring", {"base_width_mm": 20.0, "base_thickness_mm": 1.4}),
    ("base-spring", {"base_width_mm": 24.0, "base_thickness_mm": 1.0}),
]


@pytest.mark.parametrize("rig,variant", VARIANTS)
def test_three_samples_recover_true_k_and_factor(tmp_path, rig, variant):
    fits, truths = [], []
    for cut in (1, 2, 3):
        path, truth = synth_run(tmp_path, sample="spring", cut=cut, rig=rig, seed=21, cycles=3, **variant)
        fit, info = fit_run(load_run(path))
        assert info is not None and info.kind == truth["spring_kind"]
        assert fit.k_n_per_mm == pytest.approx(truth["k_n_per_mm"], rel=0.02)
        assert fit.factor == pytest.approx(truth["factor"], abs=0.01)
        assert fit.r2 > 0.99
        assert len(fit.strokes) == 3
        fits.append(fit)
        truths.append(truth)
    summary = summarize_factors(truths[0]["spring_kind"], fits)
    assert summary.factor_mean == pytest.approx(np.mean([t["factor"] for t in truths]), abs=0.01)
    assert summary.k_mean_n_per_mm == pytest.approx(np.mean([t["k_n_per_mm"] for t in truths]), rel=0.02)
