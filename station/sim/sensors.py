"""Sensor models of the virtual bench: the Vernier force sensor and the slide potentiometer.

Pure functions and small frozen dataclasses. Forces in N, voltages in V at the ADS1115 inputs,
positions in mm along the potentiometer's track (0 mm = the end read as ratio 0). The ADC's own
quantization, gain and saturation belong to the emulated ADS1115, not here.

Sign convention: the force the mechanism (or spring) pushes back on the probe with is positive,
and with the Vernier ±10 N stock calibration (F = 12.25 N − 4.9 N/V × V) it reads positive, so
the sensor output falls from about 2.5 V at 0 N toward 0.46 V at +10 N.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass

import numpy as np

VERNIER_SLOPE_N_PER_V = -4.9
"""Stock calibration slope of the Dual-Range Force Sensor, ±10 N range (BTA pin 6, 0-5 V)."""
VERNIER_INTERCEPT_N = 12.25
"""Stock calibration intercept: F = 12.25 N − 4.9 N/V × V."""
VERNIER_OUTPUT_MIN_V = 0.0
VERNIER_OUTPUT_MAX_V = 5.0
"""The 0-5 V output cannot leave its own supply rails, whatever the load."""

POT_TRAVEL_MM = 30.0
"""Electrical travel of the virtual slide potentiometer (ratio 0 -> 0 mm, ratio 1 -> 30 mm)."""
POT_ZERO_MM = 5.0
"""Nominal pot position of displacement zero (the mechanism's d = 0, the spring rigs' nominal
contact point): the station's default displacement calibration is disp_mm = 30 × ratio − 5."""


def force_to_volts(force_n: float) -> float:
    """Vernier ±10 N output voltage for a force (stock calibration inverted, rails clamped)."""
    volts = (VERNIER_INTERCEPT_N - force_n) / -VERNIER_SLOPE_N_PER_V
    return min(max(volts, VERNIER_OUTPUT_MIN_V), VERNIER_OUTPUT_MAX_V)


def volts_to_force(volts: float | np.ndarray) -> float | np.ndarray:
    """Force (N) from the Vernier output voltage with the stock ±10 N calibration."""
    return VERNIER_INTERCEPT_N + VERNIER_SLOPE_N_PER_V * volts


def force_to_volts_array(force_n: np.ndarray) -> np.ndarray:
    """Vectorised :func:`force_to_volts`."""
    volts = (VERNIER_INTERCEPT_N - force_n) / -VERNIER_SLOPE_N_PER_V
    return np.clip(volts, VERNIER_OUTPUT_MIN_V, VERNIER_OUTPUT_MAX_V)


def pot_ratio(position_mm: np.ndarray, nonlinearity: float, travel_mm: float = POT_TRAVEL_MM) -> np.ndarray:
    """Wiper ratio (0..1) of the slide pot at a track position (mm).

    The track's deviation from linear is an S-curve, ``nonlinearity × sin(2π r)`` of full scale,
    zero at both ends and the middle (a typical independent-linearity shape of a conductive-plastic
    track). Positions beyond the track ends read the end stops.
    """
    r = np.clip(np.asarray(position_mm, dtype=float) / travel_mm, 0.0, 1.0)
    return r + nonlinearity * np.sin(2.0 * math.pi * r)


@dataclass(frozen=True)
class ForceSensorModel:
    """The Vernier sensor's errors, on top of the true force (all in N)."""

    offset_n: float
    """Zero offset of this sensor at t = 0 (what a tare removes)."""
    noise_n: float
    """Standard deviation of the white noise, as a force."""
    drift_n: float
    """Amplitude of the slow offset drift (sum of three slow sinusoids, periods in drift_periods_s)."""
    drift_periods_s: tuple[float, float, float]
    drift_phases: tuple[float, float, float]

    def offset_at(self, time_s: np.ndarray) -> np.ndarray:
        """Offset plus slow drift (N) at rig times (s); zero drift at t = 0 by construction."""
        t = np.asarray(time_s, dtype=float)
        drift = np.zeros_like(t)
        weights = (0.5, 0.3, 0.2)
        for weight, period, phase in zip(weights, self.drift_periods_s, self.drift_phases):
            drift += weight * (np.sin(2.0 * math.pi * t / period + phase) - math.sin(phase))
        return self.offset_n + self.drift_n * drift

    def to_dict(self) -> dict:
        return {
            "slope_n_per_v": VERNIER_SLOPE_N_PER_V,
            "intercept_n": VERNIER_INTERCEPT_N,
            "offset_n": self.offset_n,
            "noise_n": self.noise_n,
            "drift_n": self.drift_n,
            "drift_periods_s": list(self.drift_periods_s),
        }


@dataclass(frozen=True)
class PotModel:
    """The slide potentiometer and its supply."""

    travel_mm: float
    zero_mm: float
    """True track position of displacement zero for this mount (nominal POT_ZERO_MM + mount offset)."""
    nonlinearity: float
    """Peak deviation from linear, as a fraction of full scale (S-curve, see :func:`pot_ratio`)."""
    supply_v: float
    """Mean pot supply (it is also fed to A2)."""
    ripple_v: float
    """Amplitude of the supply ripple at ripple_hz."""
    ripple_hz: float
    noise_v: float
    """White noise on each of the wiper and supply inputs (V, standard deviation)."""

    def ratio(self, disp_mm: np.ndarray) -> np.ndarray:
        """Wiper ratio for displacements measured from displacement zero (mm)."""
        return pot_ratio(self.zero_mm + np.asarray(disp_mm, dtype=float), self.nonlinearity, self.travel_mm)

    def to_dict(self) -> dict:
        return {
            "travel_mm": self.travel_mm,
            "zero_mm": self.zero_mm,
            "nominal_zero_mm": POT_ZERO_MM,
            "nonlinearity": self.nonlinearity,
            "supply_v": self.supply_v,
            "ripple_v": self.ripple_v,
            "ripple_hz": self.ripple_hz,
            "noise_v": self.noise_v,
        }


class NoiseTable:
    """Deterministic white noise as a function of time: a seeded table indexed by time.

    A table of ``2**bits`` unit normals at ``rate_hz`` repeats every ``2**bits / rate_hz``
    seconds; samples further apart than ``1 / rate_hz`` are independent. Reading it is one
    multiplication and one index, so it is cheap enough for every ADC conversion, and a read at
    a given time always returns the same value (reproducible, thread-safe).
    """

    __slots__ = ("_values", "_rate_hz", "_mask")

    def __init__(self, rng: np.random.Generator, *, rate_hz: float = 4000.0, bits: int = 17, scale: float = 1.0):
        self._values = array("d", (rng.standard_normal(1 << bits) * scale).tolist())
        self._rate_hz = rate_hz
        self._mask = (1 << bits) - 1

    def at(self, time_s: float) -> float:
        return self._values[int(time_s * self._rate_hz) & self._mask]
