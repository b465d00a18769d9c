"""Synthetic curves with known answers for the analysis tests (helpers; fixtures in conftest)."""

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class FakeEstimate:
    """Just the Estimate fields the comparison reads (the real one lives in station.model)."""

    d_mm: np.ndarray
    forward_n: np.ndarray
    reverse_n: np.ndarray
    sticking_mm: tuple = field(default=())
    name: str = "synthetic"


def bump_curve(d):
    """A base spring plus one bump: peak at 4 mm, valley near 6 mm."""
    return 0.2 * (d + 1.0) + 1.0 * np.exp(-((d - 4.0) / 0.8) ** 2)


def stroke_samples(curve, *, friction=0.1, rate_per_mm=50, travel=10.0, noise=0.0, seed=0,
                   cycles=1, offset_mm=0.0):
    """Samples of press/release cycles: (disp_mm, force_n, direction)."""
    rng = np.random.default_rng(seed)
    n = int(travel * rate_per_mm)
    xs, fs, ds = [np.full(20, offset_mm)], [np.full(20, curve(np.zeros(1))[0] - friction)], [np.zeros(20, int)]
    for _ in range(cycles):
        up = np.linspace(0, travel, n)
        down = up[::-1]
        xs += [up + offset_mm, down + offset_mm]
        fs += [curve(up) + friction, curve(down) - friction]
        ds += [np.ones(n, int), -np.ones(n, int)]
    x, f, d = np.concatenate(xs), np.concatenate(fs), np.concatenate(ds)
    return x, f + rng.normal(0, noise, f.size) if noise else f, d
