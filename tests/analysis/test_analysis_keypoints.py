"""Key points for keys and buttons on synthetic curves."""

import numpy as np
import pytest
from analysis_synth import stroke_samples

from station.model.keypoints import key_points


def click(d):
    """A tactile key: peak 0.6 N at 2 mm, drop to 0.3 N at 3 mm, bottom-out after 4 mm."""
    f = np.interp(d, [0, 2, 3, 4], [0.0, 0.6, 0.3, 0.5])
    return np.where(d > 4, 0.5 + 8.0 * (d - 4), f)


def test_click_key_points():
    x, f, d = stroke_samples(click, friction=0.02, travel=4.5, rate_per_mm=200)
    contact = ((x >= 3.2) & (d == 1)) | ((x >= 2.9) & (d == -1))
    kp = key_points(x, f, direction=d, contact=contact.astype(int))
    assert kp.peak.force_n == pytest.approx(click(np.array([4.5]))[0] + 0.02, rel=1e-6)
    assert kp.peak.disp_mm == pytest.approx(4.5)
    assert kp.tactile_peak.disp_mm == pytest.approx(2.0, abs=0.11)
    assert kp.tactile_peak.force_n == pytest.approx(0.62, abs=0.02)
    assert kp.drop_n == pytest.approx(0.3, abs=0.03)
    assert kp.snap_ratio == pytest.approx(0.3 / 0.62, abs=0.05)
    assert kp.bottom_out.disp_mm == pytest.approx(4.0, abs=0.15)
    assert kp.has_contact_channel
    assert kp.actuation.disp_mm == pytest.approx(3.2, abs=0.01)
    assert kp.release_point.disp_mm == pytest.approx(2.9, abs=0.01)
    assert kp.hysteresis_nmm == pytest.approx(0.04 * 4.5, rel=0.05)
    assert kp.force_at(1.0) == pytest.approx(0.32, abs=0.02)
    assert kp.n_press + kp.n_release + 20 == kp.n_samples


def test_contact_channel_that_never_changes_is_absent():
    x, f, d = stroke_samples(click, travel=4.5)
    kp = key_points(x, f, direction=d, contact=np.zeros(x.size))
    assert not kp.has_contact_channel and kp.actuation is None and kp.release_point is None


def test_unlabelled_import_splits_at_deepest_point():
    x, f, _ = stroke_samples(click, travel=4.5)
    kp = key_points(x[20:], f[20:])
    assert kp.press[0] == 0 and kp.release[1] == x.size - 21
    assert kp.peak.disp_mm == pytest.approx(4.5)


def test_points_in_the_recorded_frame_or_from_rest():
    x, f, d = stroke_samples(click, travel=4.5, offset_mm=2.0)
    rec = key_points(x, f, direction=d)
    rest = key_points(x, f, direction=d, frame="rest")
    assert rec.zero_mm == pytest.approx(2.0)
    assert rec.peak.disp_mm == pytest.approx(6.5)
    assert rest.peak.disp_mm == pytest.approx(4.5)
    assert rec.tactile_peak.disp_mm - rest.tactile_peak.disp_mm == pytest.approx(2.0)
    assert rec.force_at(3.0) == pytest.approx(rest.force_at(1.0))
    assert rec.travel_mm == pytest.approx(rest.travel_mm) == pytest.approx(4.5)
