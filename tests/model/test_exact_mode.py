"""The exact mode finds the true first contact: the continuous tip touches, never penetrates."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from station.model import generators
from station.model._path import fillet_corners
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
