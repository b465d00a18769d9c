"""Double-sided sliders against the reference note's frames and arm table.

The note (shared/reference/sandbox-estimator.md): a double-sided slider's base profiles start
at P0 = (-/+6.9, 1.52132) (Paper.js, y down; spring off: y = 5.27132), its arms sit 0.1 mm
further out than a single-sided slider's (0.9 mm side preload instead of 1.0), and calcForce
mirrors the RIGHT profile onto the LEFT arm, so both sides share one (u, s) frame.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from station.model import generators
from station.model.estimator import estimate
from station.model.geometry import sandbox_arm
from station.model.mechanism import Mechanism

# The note's ARM table (profile frame, mm): segment -> (SINGLE u, DOUBLE u, s).
ARM_TABLE = {
    "pivot": (7.02606, 7.12606, 20.80000),
    "root": (6.00000, 6.10000, 17.98092),
    "tip_start": (1.99384, 2.09384, 8.05919),
    "apex": (-1.00000, -0.90000, 6.78762),
    "tip_end": (1.10086, 1.20086, 1.84127),
}
# SINGLE Paper.js coordinates with the spring on; DOUBLE: x - 2.79737.
SINGLE_PAPER = {
    "pivot": (-11.22868, -19.27868),
    "tip_start": (-6.19646, -6.53787),
    "apex": (-3.20262, -5.26630),
    "tip_end": (-5.30348, -0.31995),
}
P0_SINGLE = (-4.20262, 1.52132)
P0_DOUBLE_LEFT = (-6.9, 1.52132)
P0_DOUBLE_RIGHT = (6.9, 1.52132)
DOUBLE_SHIFT_X = 2.79737


def _paper_left(u, s, p0):
    return p0[0] - u, p0[1] - s


def _us_right(x, y, p0r):
    return x - p0r[0], p0r[1] - y


@pytest.mark.parametrize("double", [False, True])
def test_arm_matches_the_note_table(double):
    arm = sandbox_arm(double)
    for name, (u_single, u_double, s) in ARM_TABLE.items():
        u, s_arm = getattr(arm, name)
        assert u == pytest.approx(u_double if double else u_single, abs=6e-6), name
        assert s_arm == pytest.approx(s, abs=6e-6), name
    assert arm.preload_mm == pytest.approx(0.9 if double else 1.0, abs=1e-12)


def test_double_arm_in_paper_coordinates_is_the_single_one_shifted():
    single, double = sandbox_arm(False), sandbox_arm(True)
    for name, (x, y) in SINGLE_PAPER.items():
        xs, ys = _paper_left(*getattr(single, name), P0_SINGLE)
        assert (xs, ys) == pytest.approx((x, y), abs=6e-6), name
        xd, yd = _paper_left(*getattr(double, name), P0_DOUBLE_LEFT)
        assert (xd, yd) == pytest.approx((x - DOUBLE_SHIFT_X, y), abs=2e-5), name
        # The spring-off slider moves P0 and the arm together: relative positions are equal.
        assert _paper_left(*getattr(double, name), (-6.9, 5.27132)) == pytest.approx((xd, yd + 3.75), abs=1e-9)


def test_right_arm_mirrored_onto_the_left_is_the_left_arm():
    """The RIGHT spring is the mirror image (x -> -x) of the LEFT one about the slider axis;
    its arm in the RIGHT (u, s) frame is the LEFT arm in the LEFT frame."""
    arm = sandbox_arm(True)
    for name in ARM_TABLE:
        x, y = _paper_left(*getattr(arm, name), P0_DOUBLE_LEFT)
        assert _us_right(-x, y, P0_DOUBLE_RIGHT) == pytest.approx(getattr(arm, name), abs=1e-12)


def _flat_angle_deg(arm):
    (pu, ps), (au, as_) = arm.pivot, arm.apex
    du, ds = au - pu, as_ - ps
    th = brentq(lambda x: pu + du * np.cos(x) - ds * np.sin(x), 0.0, np.deg2rad(20), xtol=1e-15)
    return np.rad2deg(th)


@pytest.mark.parametrize("mode", ["sandbox", "exact"])
def test_symmetric_flat_slider_has_two_equal_sides_at_0_9_mm_preload(mode):
    mech = Mechanism(generators.flat(), symmetric=True, base_spring=False)
    est = estimate(mech, mode=mode, friction=0.2, fabrication_checks=False)
    left, right = est.sides["left"], est.sides["right"]
    np.testing.assert_array_equal(left.deflection_mm, right.deflection_mm)
    single = estimate(Mechanism(generators.flat(), base_spring=False), mode=mode, friction=0.2, fabrication_checks=False)
    # 0.1 mm less preload on each side: each side's friction is below the single side's.
    assert np.all(left.friction_n < single.sides["left"].friction_n)
    np.testing.assert_allclose(est.forward_n - est.reverse_n, 2 * (left.friction_n + right.friction_n), atol=1e-12)
    if mode == "exact":
        # The apex rests on the flat edge: the analytic angle for the double arm.
        np.testing.assert_allclose(left.angle_deg, _flat_angle_deg(sandbox_arm(True)), atol=1e-9)
        assert _flat_angle_deg(sandbox_arm(True)) < _flat_angle_deg(sandbox_arm(False))


@pytest.mark.parametrize("mode", ["sandbox", "exact"])
def test_asymmetric_sides_swap_with_the_profiles(mode):
    a, b = generators.sawtooth(), generators.wave()
    ab = estimate(Mechanism(a, right=b), mode=mode, fabrication_checks=False)
    ba = estimate(Mechanism(b, right=a), mode=mode, fabrication_checks=False)
    np.testing.assert_array_equal(ab.sides["left"].force_n, ba.sides["right"].force_n)
    np.testing.assert_array_equal(ab.sides["right"].force_n, ba.sides["left"].force_n)
    np.testing.assert_array_equal(ab.forward_n, ba.forward_n)
    # Each side of a double-sided slider is the single-sided estimate at 0.9 mm preload.
    single = estimate(Mechanism(b, side_preload_mm=0.9), mode=mode, fabrication_checks=False)
    np.testing.assert_allclose(ab.sides["right"].force_n, single.sides["left"].force_n, atol=1e-12)
