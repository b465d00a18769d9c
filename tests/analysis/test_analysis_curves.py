"""Resampling never invents points; press/release split; areas."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from station.model.curves import area_between, bin_curve, direction_masks, rest_zero_mm


def test_bin_means_and_counts():
    grid = np.array([0.0, 1.0, 2.0, 3.0])
    x = np.array([0.1, -0.2, 0.9, 1.2, 3.4])
    y = np.array([1.0, 3.0, 4.0, 6.0, 9.0])
    b = bin_curve(x, y, grid)
    assert b.count.tolist() == [2, 2, 0, 1]
    assert b.force_n[0] == pytest.approx(2.0)
    assert b.force_n[1] == pytest.approx(5.0)
    assert np.isnan(b.force_n[2])  # an empty bin stays empty
    assert b.force_n[3] == pytest.approx(9.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-1, 12), st.floats(-5, 5)), min_size=0, max_size=80))
def test_resampling_never_invents_points(samples):
    grid = np.arange(0, 10.01, 0.2)
    x = np.array([s[0] for s in samples], dtype=float)
    y = np.array([s[1] for s in samples], dtype=float)
    b = bin_curve(x, y, grid)
    assert int(b.count.sum()) <= len(samples)
    assert np.all(np.isnan(b.force_n[b.count == 0]))
    assert np.all(np.isfinite(b.force_n[b.count > 0]))
    if len(samples):
        # every filled bin's mean lies within the range of real samples
        assert np.all(b.force_n[b.count > 0] <= y.max() + 1e-9)
        assert np.all(b.force_n[b.count > 0] >= y.min() - 1e-9)


def test_direction_from_labels_or_from_the_deepest_point():
    x = np.array([0, 1, 2, 3, 2, 1, 0], float)
    press, release = direction_masks(x, None)
    assert press.tolist() == [True, True, True, True, False, False, False]
    assert release.tolist() == [False, False, False, False, True, True, True]
    labels = np.array([0, 1, 1, 1, -1, -1, 0])
    press, release = direction_masks(x, labels)
    assert press.sum() == 3 and release.sum() == 2


def test_rest_zero_uses_rest_samples_before_the_press():
    x = np.array([5.0, 5.0, 5.1, 6, 7, 6, 5])
    labels = np.array([0, 0, 0, 1, 1, -1, -1])
    assert rest_zero_mm(x, labels) == pytest.approx(5.0)
    assert rest_zero_mm(x, None) == pytest.approx(5.0)


def test_area_between_does_not_bridge_gaps():
    d = np.arange(6, dtype=float)
    up = np.array([1, 1, np.nan, 1, 1, 1], float)
    lo = np.zeros(6)
    assert area_between(d, up, lo) == pytest.approx(1.0 + 2.0)


def test_turns_move_back_to_the_deepest_sample():
    from station.model.curves import refine_turns

    x = np.array([0, 1, 2, 3, 2.9, 2.8, 2, 1, 0.1, 0.2, 1, 2], float)
    labels = np.array([1, 1, 1, 1, 1, 1, -1, -1, -1, -1, 1, 1])  # each turn labelled late
    assert refine_turns(x, labels).tolist() == [1, 1, 1, 1, -1, -1, -1, -1, -1, 1, 1, 1]
    press, release = direction_masks(x, labels)
    assert np.flatnonzero(release)[0] == 4


def test_turn_after_a_hold_and_lag_labelled_rest():
    from station.model.curves import refine_turns

    x = np.array([0, 1, 2, 3, 3, 3, 2.9, 2.8, 2, 1], float)
    labels = np.array([1, 1, 1, 1, 1, 1, 1, 0, -1, -1])  # hold at 3 mm, turn seen late, a rest label
    assert refine_turns(x, labels).tolist() == [1, 1, 1, 1, 1, 1, -1, -1, -1, -1]
