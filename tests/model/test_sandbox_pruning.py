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


def _brute_winding(poly, u, s):
    a, b = poly[:-1], poly[1:]
    U, S = u[:, None], s[:, None]
    cross = (b[:, 0] - a[:, 0]) * (S - a[:, 1]) - (U - a[:, 0]) * (b[:, 1] - a[:, 1])
    up = (a[:, 1] <= S) & (b[:, 1] > S) & (cross > 0)
    down = (a[:, 1] > S) & (b[:, 1] <= S) & (cross < 0)
    return (up.sum(axis=1) - down.sum(axis=1)) != 0


def test_non_monotone_rounding_region_test_matches_brute_force():
    # Vertices 0.4 mm apart: the sandbox's fillets overlap and the rounded path backtracks.
    s = np.r_[np.arange(0, 16.4, 0.4), 16.5]
    u = 0.5 * np.sin(2 * np.pi * s / 4)
    u[0] = u[-1] = 0
    path = round_corners(np.column_stack([u, s]))
    assert not path.monotone
    rng = np.random.default_rng(7)
    qu = rng.uniform(-1.0, 1.0, 20000)
    qs = rng.uniform(-0.5, 17.0, 20000)
    poly, _ = path._region_polygon()
    np.testing.assert_array_equal(path.contains(qu, qs), _brute_winding(poly, qu, qs))
    # And the estimate runs with sane output.
    from station.model.estimator import estimate
    from station.model.mechanism import Mechanism

    prof = Profile.validated(np.column_stack([u, s]), length_mm=16.5)
    est = estimate(Mechanism(prof), fabrication_checks=False)
    assert set(est.status) == {"contact"} and 0 < est.forward_n.max() < 5
