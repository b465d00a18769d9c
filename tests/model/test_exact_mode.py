"""The exact mode finds the true first contact: the continuous tip touches, never penetrates."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from station.model import generators
from station.errors import EstimatorError
from station.model._path import fillet_corners, round_corners
from station.model.estimator import estimate
from station.model.geometry import rotate, sandbox_arm
from station.model.mechanism import Mechanism


def _min_gap(prof, angle_deg, d, corner_radius_mm=0.3):
    """Clearance of the continuous tip (densely sampled) from the exact region (cubic fillets)."""
    arm = sandbox_arm()
    tip = rotate(arm.tip_samples(4001), arm.pivot, np.deg2rad(angle_deg))
    path = fillet_corners(prof.array, corner_radius_mm)
    return path.gap(tip[:, 0], tip[:, 1] + d).min()


def test_flat_profile_contact_angle_is_analytic():
    est = estimate(Mechanism(generators.flat()), mode="exact", fabrication_checks=False)
    arm = sandbox_arm()
    (pu, ps), (au, as_) = arm.pivot, arm.apex
    du, ds = au - pu, as_ - ps
    # The apex reaches u = 0: pu + du cos(th) - ds sin(th) = 0.
    from scipy.optimize import brentq

    th = brentq(lambda x: pu + du * np.cos(x) - ds * np.sin(x), 0.0, np.deg2rad(20), xtol=1e-15)
    np.testing.assert_allclose(est.sides["left"].angle_deg, np.rad2deg(th), atol=1e-9)
    assert np.all(est.sides["left"].ratio_force == 0)


@settings(max_examples=16, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(["triangle", "sawtooth", "notch", "ramp", "bump", "wave"]),
    st.integers(0, 50),
    st.sampled_from([0.3, 0.0, 0.15]),
)
def test_exact_contact_touches_without_penetrating(kind, i, radius):
    prof = generators.GENERATORS[kind]()
    est = estimate(Mechanism(prof), mode="exact", corner_radius_mm=radius, fabrication_checks=False)
    side = est.sides["left"]
    if side.status[i] != "contact":
        return
    d = est.d_mm[i]
    # Clear at the contact angle (fillets are chords within 1e-4 mm of the cubic) ...
    assert _min_gap(prof, side.angle_deg[i], d, radius) > -2e-4
    if side.angle_deg[i] > 0.01:
        # ... and penetrating just below it (0.01 deg moves the tip by about 3e-3 mm).
        assert _min_gap(prof, side.angle_deg[i] - 0.01, d, radius) < -5e-4


def test_kerf_moves_the_edge_inward_and_lowers_the_force():
    prof = generators.bump()
    plain = estimate(Mechanism(prof), mode="exact", fabrication_checks=False)
    cut = estimate(Mechanism(prof, kerf_mm=0.1), mode="exact", fabrication_checks=False)
    assert (cut.sides["left"].deflection_mm < plain.sides["left"].deflection_mm).all()
    # On the flat parts the edge moved by exactly the kerf: the apex sits 0.1 mm further in.
    assert cut.sides["left"].contact_u_mm[0] == np.float64(cut.sides["left"].contact_u_mm[0])
    np.testing.assert_allclose(cut.sides["left"].contact_u_mm[0], -0.1, atol=1e-6)
    # The sandbox ignores the kerf, as the published tool does.
    a = estimate(Mechanism(prof), fabrication_checks=False)
    b = estimate(Mechanism(prof, kerf_mm=0.1), fabrication_checks=False)
    np.testing.assert_array_equal(a.forward_n, b.forward_n)


def _rms_pct(a, b):
    return 100 * np.sqrt(np.mean((a - b) ** 2)) / np.abs(b).max()


@pytest.mark.parametrize("name", ["triangle", "sawtooth", "notch", "ramp"])
def test_exact_rounds_corners_like_the_sandbox_and_can_keep_them_sharp(name):
    prof = generators.GENERATORS[name]()
    # On profiles without short segments the fillets are the sandbox's own.
    ours, theirs = fillet_corners(prof.array), round_corners(prof.array)
    for a, b in ((ours.p0, theirs.p0), (ours.c1, theirs.c1), (ours.c2, theirs.c2), (ours.p1, theirs.p1)):
        np.testing.assert_allclose(a, b, atol=1e-12)
    mech = Mechanism(prof, base_spring=False)
    rounded = estimate(mech, mode="exact", fabrication_checks=False)
    sharp = estimate(mech, mode="exact", corner_radius_mm=0, fabrication_checks=False)
    assert np.abs(rounded.forward_n - sharp.forward_n).max() > 0.01
    if name != "notch":  # (the tip rests on the notch's flanks: its bottom is never reached)
        # A filleted crest is lower than a sharp one: the arm deflects less there.
        assert rounded.sides["left"].deflection_mm.max() < sharp.sides["left"].deflection_mm.max() - 0.01


def test_fillets_never_index_shift_or_backtrack():
    # Segments of 0.2 mm (<= R: the vertex is kept, where the sandbox index-shifts) and
    # 0.45 mm (between R and 2R: the sandbox's fillets overlap; here both halve).
    pts = np.array([[0, 0], [0, 7.0], [0.1, 7.2], [0.6, 8.0], [0.3, 8.45], [0.9, 9.3], [0, 10], [0, 16.5]])
    path = fillet_corners(pts)
    assert path.monotone
    assert np.all(np.diff(path.node_s) > 0)
    np.testing.assert_allclose(path.p0[2], [0.1, 7.2])  # kept: its previous segment is 0.2 mm
    quirky = round_corners(pts)
    assert not np.all(np.diff(quirky.node_s) > 0)  # the sandbox's path does go back in s


@pytest.mark.parametrize("name", sorted(generators.GENERATORS))
@pytest.mark.parametrize("base", [False, True])
def test_exact_contact_with_the_sandbox_averaging_is_the_reference_notes_figure(name, base):
    """The note: an exact-geometry estimator differs from the sandbox by 2-6 % of peak (RMS)
    without the base spring and under 1 % with it. That is the exact contact on the same
    rounded edge with the sandbox's force resolution (3-sample averaging, friction 0.2)."""
    mech = Mechanism(generators.GENERATORS[name](), base_spring=base)
    sb = estimate(mech, fabrication_checks=False)
    ex = estimate(mech, mode="exact", friction=0.2, average=True, fabrication_checks=False)
    limit = 6.0 if not base else 1.0
    assert _rms_pct(ex.forward_n, sb.forward_n) < limit
    assert _rms_pct(ex.reverse_n, sb.reverse_n) < limit


def test_corner_radius_is_an_exact_mode_option():
    mech = Mechanism(generators.sawtooth())
    with pytest.raises(EstimatorError):
        estimate(mech, corner_radius_mm=0.0)
    for bad in (-0.1, float("nan"), 5.0):
        with pytest.raises(EstimatorError):
            estimate(mech, mode="exact", corner_radius_mm=bad)
    # The sandbox mode can be asked not to average (its contacts are unchanged).
    a = estimate(mech, fabrication_checks=False)
    b = estimate(mech, average=False, fabrication_checks=False)
    np.testing.assert_array_equal(a.sides["left"].angle_deg, b.sides["left"].angle_deg)
    assert not np.array_equal(a.forward_n, b.forward_n)


@pytest.mark.parametrize("name", ["sawtooth", "triangle", "notch"])
def test_the_kerf_erodes_the_filleted_edge_continuously(name):
    # Fillet first, then erode: a vanishing kerf gives the unkerfed curve (crests and valleys
    # keep their fillets), and a real one lowers every crest.
    prof = generators.GENERATORS[name]()
    plain = estimate(Mechanism(prof, base_spring=False), mode="exact", fabrication_checks=False)
    tiny = estimate(Mechanism(prof, base_spring=False, kerf_mm=1e-6), mode="exact", fabrication_checks=False)
    assert _rms_pct(tiny.forward_n, plain.forward_n) < 0.5
    cut = estimate(Mechanism(prof, base_spring=False, kerf_mm=0.1), mode="exact", fabrication_checks=False)
    assert cut.sides["left"].deflection_mm.max() < plain.sides["left"].deflection_mm.max() - 0.05
