"""Fixtures for the bench-physics tests: sampling a source like the firmware and ADC would."""

from __future__ import annotations

import numpy as np
import pytest

LSB_V = 6.144 / 32768  # ADS1115 at gain 2/3


def sample(source, t0_s: float, t1_s: float, rate_sps: float = 250.0) -> dict[str, np.ndarray]:
    """Read the source at a steady rate: A0, A1, A2 quantized as the ADS1115 at gain 2/3 would,
    converted with the nominal calibrations of docs/virtual-rig.md (force not tared)."""
    times = np.arange(t0_s, t1_s, 1.0 / rate_sps)
    volts = np.array([source.pin_voltages(t) for t in times])
    counts = np.round(volts / LSB_V)
    force = 12.25 - 4.9 * counts[:, 0] * LSB_V
    disp = 30.0 * counts[:, 1] / counts[:, 2] - 5.0
    contact = np.array([source.contact(t) for t in times])
    return {"time_s": times, "force_n": force, "disp_mm": disp, "contact": contact, "volts": volts}


@pytest.fixture
def sampler():
    return sample
