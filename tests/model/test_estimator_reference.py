"""The estimator's curves equal those pinned in ``tests/data/estimator_reference.npz``.

The reference was computed by the scalar-era implementation (the commit is named in the file;
``make_estimator_reference.py`` regenerates it) on a matrix of profiles, sides, springs,
steps and both modes. The vectorised estimator must reproduce every curve to 1e-9 N and every
contact angle and status exactly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from make_estimator_reference import OUT, arrays, cases
from station.model.estimator import estimate

TOL_N = 1e-9


@pytest.fixture(scope="module")
def reference():
    with np.load(OUT) as data:
        return {k: data[k] for k in data.files}


def test_the_reference_covers_the_matrix(reference):
    keys = [k for k, _, _ in cases()]
    assert list(reference["cases"]) == keys
    assert len(keys) > 250
    assert str(reference["commit"]).strip()


@pytest.mark.parametrize("mode", ["sandbox", "exact"])
def test_every_curve_matches_the_reference(reference, mode):
    worst = 0.0
    checked = 0
    for key, mech, kw in cases():
        if kw["mode"] != mode:
            continue
        est = estimate(mech, fabrication_checks=False, **kw)
        got = arrays(est)
        for name, arr in got.items():
            ref = reference[f"{key}|{name}"]
            assert arr.shape == ref.shape, f"{key} {name}: {arr.shape} samples, reference {ref.shape}"
            if name.endswith(("status", "angle_deg")):
                np.testing.assert_array_equal(arr, ref, err_msg=f"{key} {name}")
            else:
                delta = float(np.max(np.abs(arr - ref))) if arr.size else 0.0
                assert delta <= TOL_N, f"{key} {name}: max |delta| {delta:.3g} N"
                worst = max(worst, delta)
        checked += 1
    assert checked > 100
    print(f"{mode}: {checked} curves, max |delta| {worst:.3g} N")
