"""Property tests of the estimator (hypothesis) and its bad-input errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from station.errors import EstimatorError, ProfileError, StationError, UsageError
from station.model import generators
from station.model.estimator import estimate
from station.model.mechanism import Mechanism
from station.model.profile import Profile

FAST = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def profiles(draw):
    kind = draw(st.sampled_from(["bump", "triangle", "detent", "notch", "wave", "sawtooth", "ramp"]))
    if kind == "bump":
        return generators.bump(draw(st.floats(8, 13)), draw(st.floats(1.5, 4)), draw(st.floats(0.2, 2.0)))
    if kind == "triangle":
        a = draw(st.floats(7, 12))
        return generators.triangle(a, a + draw(st.floats(1.5, 3.0)), draw(st.floats(0.2, 1.5)))
    if kind == "detent":
        return generators.detent(draw(st.floats(8, 13)), draw(st.floats(1.0, 3.0)), draw(st.floats(0.1, 0.9)))
    if kind == "notch":
        return generators.notch(draw(st.floats(8, 13)), draw(st.floats(1.0, 2.5)), draw(st.floats(0.1, 0.9)))
    if kind == "wave":
        return generators.wave(periods=draw(st.integers(1, 4)), amplitude_mm=draw(st.floats(0.1, 0.8)))
    if kind == "sawtooth":
        return generators.sawtooth(teeth=draw(st.integers(1, 5)), height_mm=draw(st.floats(0.2, 1.0)),
                                   rising=draw(st.booleans()))
    return generators.ramp(height_mm=draw(st.floats(0.3, 2.0)))


@FAST
@given(profiles(), st.sampled_from(["sandbox", "exact"]), st.booleans())
def test_symmetric_sides_are_equal_and_add_up_to_total_minus_base(prof, mode, base):
    est = estimate(Mechanism(prof, symmetric=True, base_spring=base), mode=mode, fabrication_checks=False)
    left, right = est.sides["left"], est.sides["right"]
    np.testing.assert_array_equal(left.force_n, right.force_n)
    np.testing.assert_array_equal(left.friction_n, right.friction_n)
    np.testing.assert_allclose(est.forward_n - est.base_n, left.force_n + left.friction_n + right.force_n + right.friction_n, atol=1e-12)
    np.testing.assert_allclose(est.reverse_n - est.base_n, left.force_n - left.friction_n + right.force_n - right.friction_n, atol=1e-12)


@FAST
@given(profiles())
def test_double_sided_has_the_preload_of_a_single_side_minus_the_tolerance(prof):
    double = estimate(Mechanism(prof, symmetric=True), fabrication_checks=False)
    single_09 = estimate(Mechanism(prof, side_preload_mm=0.9), fabrication_checks=False)
    single = estimate(Mechanism(prof), fabrication_checks=False)
    np.testing.assert_allclose(double.sides["left"].force_n, single_09.sides["left"].force_n, atol=1e-12)
    # 0.1 mm less preload: less deflection on the flat parts (d = 0 is flat in every generator).
    assert double.sides["left"].deflection_mm[0] < single.sides["left"].deflection_mm[0]


@FAST
@given(st.floats(0.0, 0.6), st.sampled_from([1.0, 1.2, 1.45, 1.8, 2.3]), st.sampled_from(["sandbox", "exact"]),
       st.booleans())
def test_flat_profile_forward_minus_reverse_is_twice_the_friction(mu, thickness, mode, base):
    mech = Mechanism(generators.flat(), side_thickness_mm=thickness, base_spring=base)
    est = estimate(mech, mode=mode, friction=mu, fabrication_checks=False)
    side = est.sides["left"]
    assert np.abs(side.force_n).max() < 1e-12
    np.testing.assert_allclose(est.forward_n - est.reverse_n, 2 * side.friction_n, atol=1e-12)
    expected = mu * est.k_side_n_per_mm * side.deflection_mm * side.ratio_friction
    np.testing.assert_allclose(side.friction_n, expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(est.forward_n + est.reverse_n, 2 * est.base_n, atol=1e-12)


@FAST
@given(st.lists(st.tuples(st.floats(allow_nan=True, allow_infinity=True, width=32),
                          st.floats(allow_nan=True, allow_infinity=True, width=32)), max_size=8))
def test_arbitrary_points_are_a_profile_or_a_profile_error(points):
    try:
        prof = Profile.validated(points, length_mm=16.5)
    except ProfileError:
        return
    assert prof.array[0, 1] == 0 and math.isclose(prof.array[-1, 1], 16.5, abs_tol=1e-6)


@pytest.mark.parametrize(
    "points, match",
    [
        ([[0, 0]], "at least 2"),
        ([[0, 0], [float("nan"), 5], [0, 16.5]], "non-finite"),
        ([[0, 0], [1, 8], [1, 7], [0, 16.5]], "increase strictly"),
        ([[0, 1], [0, 16.5]], "start at s = 0"),
        ([[0, 0], [0, 17.5]], "outside"),
        ([[0, 0], [0, 15]], "must end at s = 16.5"),
        ([[0, 0], [4.5, 8], [0, 16.5]], r"\|u\|"),
        ([[0, 0], [0.5, 16.5]], "u = 0"),
        ([[0, 0], ["a", 3], [0, 16.5]], "numbers"),
        ([[0, 0], [1, 2, 3], [0, 16.5]], "pair"),
    ],
)
def test_profile_validation_names_the_problem(points, match):
    with pytest.raises(ProfileError, match=match):
        Profile.validated(points, length_mm=16.5)


def test_bad_estimator_arguments_are_station_errors():
    mech = Mechanism(generators.flat())
    with pytest.raises(EstimatorError):
        estimate(mech, mode="magic")
    with pytest.raises(EstimatorError):
        estimate(mech, step_mm=0.3)
    with pytest.raises(EstimatorError):
        estimate(mech, step_mm=-1)
    with pytest.raises(EstimatorError):
        estimate(mech, friction=float("nan"))
    with pytest.raises(StationError):
        estimate(Mechanism(generators.flat(), side_thickness_mm=1.55))
    with pytest.raises(UsageError):
        Mechanism(generators.flat(), right=generators.flat(), symmetric=True)
    with pytest.raises(ProfileError):
        Mechanism(generators.flat(), travel_mm=8.0)


def test_mechanism_round_trips_through_a_dict():
    import json

    mech = Mechanism(generators.bump(), right=generators.notch(), base_spring=False, kerf_mm=0.05, side_factor=0.6)
    again = Mechanism.from_dict(json.loads(json.dumps(mech.to_dict())))
    assert again == mech and again.sides == "double"


def test_sticking_ranges_are_where_release_is_below_zero():
    est = estimate(Mechanism(generators.triangle(), base_spring=False), fabrication_checks=False)
    assert est.sticking_mm, "the spring-less bump must stick somewhere"
    for a, b in est.sticking_mm:
        inside = (est.d_mm >= a - 1e-9) & (est.d_mm <= b + 1e-9)
        assert (est.reverse_n[inside] < 0).all()
    covered = np.zeros(len(est.d_mm), bool)
    for a, b in est.sticking_mm:
        covered |= (est.d_mm >= a - 1e-9) & (est.d_mm <= b + 1e-9)
    assert ((est.reverse_n < 0) == covered).all()
    assert any("stick" in w for w in est.warnings)


def test_over_deflection_and_exceed_are_warned():
    tall = Profile.validated([(0, 0), (0, 9), (3.9, 12), (3.9, 14), (0, 16.5)], length_mm=16.5)
    est = estimate(Mechanism(tall), fabrication_checks=False)
    assert any("past its 4 mm maximum" in w or "exceeds" in w for w in est.warnings)
    assert "exceed" in est.status or est.sides["left"].deflection_mm.max() > 4


@st.composite
def polylines(draw):
    n = draw(st.integers(1, 12))
    gaps = draw(st.lists(st.floats(0.05, 3.0), min_size=n, max_size=n))
    us = draw(st.lists(st.floats(-3.5, 3.5), min_size=n, max_size=n))
    s = np.cumsum(gaps)
    s = 0.2 + s * (16.0 / (s[-1] + gaps[0]))
    pts = [(0.0, 0.0)] + [(float(u), float(x)) for u, x in zip(us, s)] + [(0.0, 16.5)]
    return Profile.validated(pts, length_mm=16.5)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polylines(), st.one_of(st.none(), polylines()), st.sampled_from(["sandbox", "exact"]), st.booleans())
def test_any_valid_profile_gives_a_finite_curve(left, right, mode, base):
    est = estimate(Mechanism(left, right=right, base_spring=base), mode=mode)
    assert np.isfinite(est.forward_n).all() and np.isfinite(est.reverse_n).all()
    assert (est.forward_n >= est.reverse_n - 1e-12).all()  # friction never helps the press
    assert len(est.status) == len(est.d_mm) == 51
    for side in est.sides.values():
        assert (side.deflection_mm >= 0).all() and (side.friction_n >= 0).all()
        ok = np.array([x == "contact" for x in side.status])
        assert np.isfinite(side.contact_s_mm[ok]).all() and np.isnan(side.contact_s_mm[~ok]).all()


@pytest.mark.parametrize("mode", ["sandbox", "exact"])
def test_a_deep_detent_loses_contact_and_says_so(mode):
    est = estimate(Mechanism(generators.detent(width_mm=4, depth_mm=2.5), base_spring=False), mode=mode)
    lost = np.array([s == "no_contact" for s in est.status])
    assert lost.any() and not lost[0] and not lost[-1]
    assert np.all(est.forward_n[lost] == 0) and np.all(est.reverse_n[lost] == 0)
    assert any("loses contact" in w for w in est.warnings)
