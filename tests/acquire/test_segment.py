"""Press / release / rest labelling from displacement."""

from __future__ import annotations

import itertools

import numpy as np

from station.acquire.segment import SegmentParams, Segmenter, segment


def triangle_cycles(n_cycles=3, rate=500.0, travel_mm=8.0, noise_mm=0.005, seed=0):
    t = np.arange(0, 4 * n_cycles, 1 / rate)
    c = t % 4  # 1 s rest, 1 s press, 1 s release, 1 s rest
    d = np.where(c < 1, 0, np.where(c < 2, (c - 1) * travel_mm, np.where(c < 3, travel_mm * (3 - c), 0)))
    return t, d + np.random.default_rng(seed).normal(0, noise_mm, len(t))


def test_three_cycles_give_press_release_rest_in_order():
    t, d = triangle_cycles()
    direction, stroke, cycles = segment(t, d)
    assert cycles == 3
    runs = [k for k, _ in itertools.groupby(direction.tolist())]
    assert runs == [0, 1, -1] * 3 + [0]
    assert stroke.max() == 6
    press = direction == 1
    # press samples are where displacement rises: their mean speed is positive
    assert np.mean(np.diff(d)[press[:-1]]) > 0 and np.mean(np.diff(d)[(direction == -1)[:-1]]) < 0


def test_labels_lag_a_turning_point_by_little_travel():
    t, d = triangle_cycles(n_cycles=1, noise_mm=0.0)
    direction, _, _ = segment(t, d, SegmentParams(hysteresis_mm=0.05))
    first_release = np.flatnonzero(direction == -1)[0]
    assert d.max() - d[first_release] <= 0.05 + 0.02


def test_streaming_in_blocks_equals_whole():
    t, d = triangle_cycles()
    whole_dir, whole_stroke, _ = segment(t, d)
    seg = Segmenter()
    parts = [seg.label(t[i:i + 37], d[i:i + 37]) for i in range(0, len(t), 37)]
    assert np.array_equal(np.concatenate([p[0] for p in parts]), whole_dir)
    assert np.array_equal(np.concatenate([p[1] for p in parts]), whole_stroke)


def test_nan_displacement_keeps_label():
    t, d = triangle_cycles(n_cycles=1)
    d[600:650] = np.nan
    direction, _, _ = segment(t, d)
    assert (direction[600:650] == direction[599]).all()
