"""The sandbox mode reproduces the published sandbox's reference curves sample by sample."""

from __future__ import annotations

import numpy as np
import pytest

from station.model.estimator import estimate
from station.model.mechanism import Mechanism
from station.model.profile import Profile

from sandbox_fixtures import FIXTURES


def _estimate(fx: dict):
    assert fx["sides"] == "SINGLE", "the published sandbox fixtures are single-sided"
    prof = Profile.validated(fx["profiles"]["left"]["points_us"], name=fx["case"])
    return estimate(Mechanism(prof, base_spring=fx["spring_enabled"]), fabrication_checks=False)


def test_the_fixtures_are_there():
    missing = [p.name for p in FIXTURES if not p.is_file()]
    assert not missing, f"tests/data/reference lacks {missing}"


def test_forward_and_reverse_match_within_a_micronewton(sandbox_fixture):
    est = _estimate(sandbox_fixture)
    fw = np.array(sandbox_fixture["force"])
    rv = np.array(sandbox_fixture["forceReverse"])
    peak = np.abs(fw).max()
    np.testing.assert_allclose(est.d_mm, sandbox_fixture["d"], atol=1e-12)
    assert np.abs(est.forward_n - fw).max() < 1e-6
    assert np.abs(est.reverse_n - rv).max() < 1e-6
    # The acceptance bound, for the record: 1 % of the peak at every sample.
    assert np.abs(est.forward_n - fw).max() < 0.01 * peak


def test_intermediate_values_match(sandbox_fixture):
    est = _estimate(sandbox_fixture)
    side = est.sides["left"]
    ref = sandbox_fixture["per_profile"]["left"]
    np.testing.assert_array_equal(side.angle_deg, ref["angle"])  # whole bisection steps
    np.testing.assert_allclose(side.deflection_mm, ref["deflection"], atol=1e-9)
    np.testing.assert_allclose(side.ratio_force, ref["ratioForce"], atol=1e-7)
    np.testing.assert_allclose(side.ratio_friction, ref["ratioFriction"], atol=1e-7)
    np.testing.assert_allclose(side.contact_s_mm, ref["contact_s"], atol=1e-7)
    np.testing.assert_allclose(side.contact_u_mm, ref["contact_u"], atol=1e-7)
    np.testing.assert_allclose(side.force_n, ref["force"], atol=1e-8)
    np.testing.assert_allclose(side.friction_n, ref["friction"], atol=1e-8)
    assert all(s == "contact" for s in side.status)


def test_corner_rounding_matches_the_effective_path(sandbox_fixture):
    from station.model._path import round_corners

    path = round_corners(np.array(sandbox_fixture["profiles"]["left"]["points_us"], dtype=float))
    eff = np.array(sandbox_fixture["per_profile"]["left"]["effective_path_us"])
    nodes = np.vstack([path.p0, path.p1[-1:]])
    np.testing.assert_allclose(nodes, eff[:, :2], atol=1e-12)
    np.testing.assert_allclose(path.c1 - path.p0, eff[:-1, 4:6], atol=1e-12)
    np.testing.assert_allclose(path.c2 - path.p1, eff[1:, 2:4], atol=1e-12)


def test_base_spring_force_is_the_sandbox_springforce(sandbox_fixture):
    est = _estimate(sandbox_fixture)
    if sandbox_fixture["spring_enabled"]:
        np.testing.assert_allclose(est.base_n, sandbox_fixture["springForce"], rtol=1e-12)
    else:
        assert not est.base_n.any()


def test_parametric_arm_is_the_sandbox_arm(sandbox_fixture):
    from station.model.geometry import sandbox_arm

    arm = sandbox_arm()
    ref = sandbox_fixture["geometry"]["arm_points_left_frame"]
    names = {"pivot": "pivot_ring_centre", "root": "arm_root", "tip_start": "tip_start", "apex": "tip_apex", "tip_end": "tip_end"}
    for ours, theirs in names.items():
        np.testing.assert_allclose(getattr(arm, ours), (ref[theirs]["u"], ref[theirs]["s"]), atol=1e-12)
    assert arm.max_angle_deg == sandbox_fixture["parameters"]["side"]["angle"]


def test_side_spring_parameters_shape_the_arm():
    from station.errors import UsageError
    from station.model.generators import flat

    base = Mechanism(flat()).arm()
    longer = Mechanism(flat(), side_throw_mm=7.5).arm()
    assert longer.apex[0] == pytest.approx(-1.0)  # the preload is kept
    assert longer.pivot[0] > base.pivot[0]  # the ring moves away to throw further
    with pytest.raises(UsageError):
        Mechanism(flat(), side_throw_mm=20.0)
