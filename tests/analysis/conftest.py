"""Fixtures of the analysis tests."""

import numpy as np
import pytest
from analysis_synth import FakeEstimate, bump_curve


@pytest.fixture
def synthetic_estimate():
    d = np.round(np.arange(0, 10.0001, 0.2), 10)
    return FakeEstimate(d, bump_curve(d) + 0.1, bump_curve(d) - 0.1)
