"""Motion of the probe on the virtual bench: press strokes, dwells, rests and hand jitter.

Positions are displacements in mm from displacement zero (the mechanism's d = 0, or the spring
rigs' nominal contact point), positive pressing in. Times in s. Every cycle of the same source
has the same fixed period, so the cycle a rig time falls in is one division; what varies from
cycle to cycle (the hand's speed, its tremor) is absorbed by the rest at the end of the cycle.

One cycle, from its start::

    rest_s at rest_mm | move rest_mm -> bottom_mm | dwell_s at bottom_mm
    | move bottom_mm -> top_mm | dwell_s at top_mm | move top_mm -> rest_mm | rest at rest_mm

Each move has raised-cosine speed ramps (``accel_s``) and otherwise constant speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GRID_S = 0.001
"""Time step of the precomputed cycle tables (s); sources interpolate linearly between steps."""


@dataclass(frozen=True)
class Tremor:
    """Hand tremor: a sum of sinusoids in absolute rig time (mm, Hz, rad)."""

    amplitudes_mm: tuple[float, ...]
    frequencies_hz: tuple[float, ...]
    phases: tuple[float, ...]

    @classmethod
    def draw(cls, rng: np.random.Generator, rms_mm: float) -> "Tremor":
        """Three components between 3 and 9 Hz whose total RMS is ``rms_mm``."""
        weights = rng.uniform(0.5, 1.0, 3)
        amplitudes = weights / math.sqrt(float(np.sum(weights**2)) / 2.0) * rms_mm
        return cls(
            amplitudes_mm=tuple(float(a) for a in amplitudes),
            frequencies_hz=tuple(float(f) for f in rng.uniform(3.0, 9.0, 3)),
            phases=tuple(float(p) for p in rng.uniform(0.0, 2.0 * math.pi, 3)),
        )

    def at(self, time_s: np.ndarray) -> np.ndarray:
        out = np.zeros_like(time_s, dtype=float)
        for amplitude, freq, phase in zip(self.amplitudes_mm, self.frequencies_hz, self.phases):
            out += amplitude * np.sin(2.0 * math.pi * freq * time_s + phase)
        return out


@dataclass(frozen=True)
class StrokePlan:
    """What the hand does in every cycle (mm, mm/s, s)."""

    rest_mm: float
    """Where the probe waits between cycles (unloaded)."""
    top_mm: float
    """Top of the measured stroke (displacement zero for a mechanism)."""
    bottom_mm: float
    """Deepest point of the stroke."""
    speed_mm_s: float
    dwell_s: float
    """Hold time at the bottom and at the top of each stroke."""
    rest_s: float
    """Minimum unloaded rest at the start of each cycle."""
    lead_in_s: float
    """Unloaded time before the first cycle (time to tare)."""
    accel_s: float = 0.1
    speed_spread: float = 0.03
    """Relative SD of the hand's speed, drawn per move (clipped at two SD)."""

    def __post_init__(self) -> None:
        if not self.speed_mm_s > 0:
            raise ValueError("speed_mm_s must be positive")
        if self.dwell_s < 0 or self.rest_s < 0 or self.lead_in_s < 0:
            raise ValueError("dwell_s, rest_s and lead_in_s must not be negative")
        if not self.bottom_mm > self.top_mm >= self.rest_mm:
            raise ValueError("the stroke must go rest_mm <= top_mm < bottom_mm")

    def _move_s(self, distance_mm: float, speed_mm_s: float) -> float:
        return distance_mm / speed_mm_s + self.accel_s

    @property
    def period_s(self) -> float:
        """Fixed cycle period (s), long enough for the slowest allowed hand."""
        slowest = self.speed_mm_s * (1.0 - 2.0 * self.speed_spread)
        moves = self._move_s(self.bottom_mm - self.rest_mm, slowest) + self._move_s(
            self.bottom_mm - self.top_mm, slowest
        )
        if self.top_mm > self.rest_mm:
            moves += self._move_s(self.top_mm - self.rest_mm, slowest)
        return round(self.rest_s + 2.0 * self.dwell_s + moves + 0.05, 3)

    def draw_speed_factors(self, rng: np.random.Generator) -> tuple[float, float]:
        """Relative hand speed of the press and of the release of one cycle."""
        lo, hi = 1.0 - 2.0 * self.speed_spread, 1.0 + 2.0 * self.speed_spread
        press, release = np.clip(1.0 + self.speed_spread * rng.standard_normal(2), lo, hi)
        return float(press), float(release)

    def to_dict(self) -> dict:
        return {
            "rest_mm": self.rest_mm,
            "top_mm": self.top_mm,
            "bottom_mm": self.bottom_mm,
            "speed_mm_s": self.speed_mm_s,
            "dwell_s": self.dwell_s,
            "rest_s": self.rest_s,
            "lead_in_s": self.lead_in_s,
            "accel_s": self.accel_s,
            "speed_spread": self.speed_spread,
            "period_s": self.period_s,
        }


def _move(start_mm: float, end_mm: float, speed_mm_s: float, accel_s: float, dt_s: float) -> np.ndarray:
    """Positions (mm) of one move sampled every dt_s, from start (excluded) to end (included)."""
    distance = abs(end_mm - start_mm)
    if distance == 0.0:
        return np.empty(0)
    duration = distance / speed_mm_s + accel_s
    n = max(2, int(round(duration / dt_s)))
    tau = np.arange(1, n + 1) * (duration / n)
    ramp = np.minimum(1.0, np.minimum(tau, duration - tau) / accel_s) if accel_s > 0 else np.ones(n)
    speed = 0.5 - 0.5 * np.cos(math.pi * np.clip(ramp, 0.0, 1.0))
    travelled = np.cumsum(speed)
    return start_mm + (end_mm - start_mm) * travelled / travelled[-1]


def cycle_positions(
    plan: StrokePlan, speed_factors: tuple[float, float], dt_s: float = GRID_S
) -> tuple[np.ndarray, np.ndarray]:
    """Commanded probe positions of one cycle on its time grid, without tremor.

    Returns ``(position_mm, loaded)``: both of length ``round(period_s / dt_s) + 1`` (the last
    point is the next cycle's first); ``loaded`` is 1.0 while the hand drives the probe (moves
    and dwells) and 0.0 while it rests, for the tremor envelope.
    """
    n_total = int(round(plan.period_s / dt_s)) + 1
    press, release = speed_factors
    dwell_n = int(round(plan.dwell_s / dt_s))
    segments = [
        np.full(int(round(plan.rest_s / dt_s)) + 1, plan.rest_mm),
        _move(plan.rest_mm, plan.bottom_mm, plan.speed_mm_s * press, plan.accel_s, dt_s),
        np.full(dwell_n, plan.bottom_mm),
        _move(plan.bottom_mm, plan.top_mm, plan.speed_mm_s * release, plan.accel_s, dt_s),
        np.full(dwell_n, plan.top_mm),
        _move(plan.top_mm, plan.rest_mm, plan.speed_mm_s * release, plan.accel_s, dt_s),
    ]
    rest_n = segments[0].size
    driven = np.concatenate(segments)
    if driven.size > n_total:
        raise ValueError("cycle does not fit its period")  # period_s allows for the slowest hand
    position = np.concatenate([driven, np.full(n_total - driven.size, plan.rest_mm)])
    loaded = np.zeros(n_total)
    loaded[rest_n - 1 : driven.size] = 1.0
    return position, _smooth_envelope(loaded, int(round(0.1 / dt_s)))


def _smooth_envelope(mask: np.ndarray, width: int) -> np.ndarray:
    """A 0/1 mask with raised-cosine edges `width` samples long (the tremor fades in and out)."""
    if width < 2:
        return mask
    kernel = 0.5 - 0.5 * np.cos(2.0 * math.pi * np.arange(1, width + 1) / (width + 1))
    kernel /= kernel.sum()
    return np.convolve(mask, kernel, mode="same")
