"""The pruned sandbox search gives exactly the answers of the full (unpruned) search."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from station.model import _sandbox as sb
from station.model import generators
from station.model._path import round_corners
from station.model.geometry import sandbox_arm
from station.model.profile import Profile


def _both(points, double=False, n=51):
    arm = sandbox_arm(double)
    path = round_corners(np.asarray(points, dtype=float))
    d = np.arange(n) * (10.0 / (n - 1))
    return sb.contact_on_path(arm, path, d), sb._search(arm, path, d, None), path


def _assert_same(fast, full):
    np.testing.assert_array_equal(fast.status, full.status)
    np.testing.assert_array_equal(fast.angle_deg, full.angle_deg)
    np.testing.assert_array_equal(fast.point, full.point)
    np.testing.assert_array_equal(fast.tangent, full.tangent)


@pytest.mark.parametrize("name", sorted(generators.GENERATORS))
@pytest.mark.parametrize("double", [False, True])
def test_generators(name, double):
    fast, full, path = _both(generators.GENERATORS[name]().array, double)
    assert path.monotone  # the pruned search was really used
    _assert_same(fast, full)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.floats(-1.5, 2.5), st.floats(0.15, 2.0)), min_size=1, max_size=9), st.booleans())
def test_random_polylines(steps, double):
    s = 4.5 + np.cumsum([ds for _, ds in steps])
    if s[-1] >= 16.0:
        s = 4.5 + (s - 4.5) * (11.0 / (s[-1] - 4.5))
    pts = [(0.0, 0.0), (0.0, 4.5)] + [(u, float(si)) for (u, _), si in zip(steps, s)] + [(0.0, 16.5)]
    prof = Profile.validated(pts, length_mm=16.5)
    fast, full, _ = _both(prof.array, double, n=26)
    _assert_same(fast, full)
