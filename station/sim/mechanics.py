"""Force laws of the virtual bench: the specimen's true properties and the force on the probe.

Displacements x in mm from displacement zero, positive pressing in; forces in N, positive
resisting the press. Friction-like effects follow a Dahl state ``z`` in [-1, 1] (+1 while
pressing, -1 while releasing) that turns over within ``DAHL_LENGTH_MM`` of travel after the
motion reverses, so a dwell holds its friction and hand tremor makes small inner loops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

SIDE_FACTOR_MEAN, SIDE_FACTOR_SD = 0.57, 0.02
BASE_FACTOR_MEAN, BASE_FACTOR_SD = 0.49, 0.005
KERF_RANGE_MM = (0.05, 0.15)
FRICTION_MEAN, FRICTION_SD = 0.21, 0.015
FRICTION_ALONG_STROKE = 0.05
"""Relative SD of the friction coefficient along the stroke (edge texture of the cut)."""
GUIDE_FRICTION_RANGE_N = (0.005, 0.02)
MOUNT_OFFSET_SD_MM = 0.05
ONSET_RANGE_MM = (0.05, 0.25)
DAHL_LENGTH_MM = 0.02
SEAT_MM = 0.03
"""Probe travel over which the load moves from the slider's top stop onto the probe."""


@dataclass(frozen=True)
class CutTruth:
    """What makes this laser cut differ from the estimator's nominal mechanism or spring."""

    side_factor: float
    base_factor: float
    kerf_mm: float
    friction: float
    """Mean POM-on-POM friction coefficient of this cut."""
    friction_waves: tuple[tuple[float, float], ...]
    """(wavelength_mm, phase) of the friction's variation along the stroke."""
    guide_friction_n: float
    """Constant friction of the slider in its guide (N), both directions."""
    mount_offset_mm: float
    """How far the mounted mechanism's d = 0 sits from the nominal pot zero (mm)."""
    onset_mm: float
    """Spring rigs: probe displacement where the spring's linear law extrapolates to 0 N."""
    actuation_offset_mm: float
    """Where this cut's copper-tape contact closes, relative to the configured actuation point."""

    @classmethod
    def draw(cls, rng: np.random.Generator) -> "CutTruth":
        """Draw one cut. The order of draws is fixed so that a (seed, cut) always gives the same cut."""
        side = float(np.clip(rng.normal(SIDE_FACTOR_MEAN, SIDE_FACTOR_SD), 0.50, 0.64))
        base = float(np.clip(rng.normal(BASE_FACTOR_MEAN, BASE_FACTOR_SD), 0.475, 0.505))
        kerf = float(rng.uniform(*KERF_RANGE_MM))
        friction = float(np.clip(rng.normal(FRICTION_MEAN, FRICTION_SD), 0.17, 0.25))
        waves = tuple((float(w), float(p)) for w, p in zip(rng.uniform(1.0, 4.0, 3), rng.uniform(0, 2 * math.pi, 3)))
        guide = float(rng.uniform(*GUIDE_FRICTION_RANGE_N))
        mount = float(np.clip(rng.normal(0.0, MOUNT_OFFSET_SD_MM), -0.15, 0.15))
        onset = float(rng.uniform(*ONSET_RANGE_MM))
        actuation = float(np.clip(rng.normal(0.0, 0.05), -0.1, 0.1))
        return cls(side, base, kerf, friction, waves, guide, mount, onset, actuation)

    def friction_scale(self, d_mm: np.ndarray) -> np.ndarray:
        """Local friction coefficient over the mean one, along the stroke (mean 1, SD ~5 %)."""
        wobble = sum(np.sin(2 * math.pi * d_mm / w + p) for w, p in self.friction_waves)
        return 1.0 + FRICTION_ALONG_STROKE * math.sqrt(2.0 / len(self.friction_waves)) * wobble


@dataclass(frozen=True)
class SpringLaw:
    """A single spring deflected by the probe: linear past its onset, with a toe and a stiffening end.

    ``F = k × (x − onset_mm)`` in the linear range. Over ``toe_mm`` around the onset the probe
    seats on the spring (force rises quadratically, C1-continuous with the line). Past
    ``rated_mm`` of deflection the spring stiffens: ``+ k × stiffening_per_mm × (δ − rated)²``.
    Material hysteresis: pressing reads ``(1 + hysteresis)``, releasing ``(1 − hysteresis)`` times
    the elastic force, so the mean of press and release is the elastic law.
    """

    k_n_per_mm: float
    onset_mm: float
    rated_mm: float
    toe_mm: float = 0.1
    stiffening_per_mm: float = 0.3
    hysteresis: float = 0.003

    def elastic_n(self, x_mm: np.ndarray) -> np.ndarray:
        delta = np.asarray(x_mm, dtype=float) - self.onset_mm
        half = self.toe_mm / 2.0
        toe = self.k_n_per_mm * (delta + half) ** 2 / (2.0 * self.toe_mm)
        force = np.where(delta <= -half, 0.0, np.where(delta < half, toe, self.k_n_per_mm * delta))
        over = np.maximum(delta - self.rated_mm, 0.0)
        return force + self.k_n_per_mm * self.stiffening_per_mm * over**2

    def force_n(self, x_mm: np.ndarray, z: np.ndarray) -> np.ndarray:
        return self.elastic_n(x_mm) * (1.0 + self.hysteresis * np.asarray(z))


@dataclass(frozen=True, eq=False)
class MechanismLaw:
    """A whole mechanism: force tables from the model's exact estimator, plus the slider's stops.

    ``conservative_n`` is the mean of the estimator's forward and reverse curves (springs and
    profile), ``friction_n`` half their difference times this cut's friction variation along the
    stroke: press = conservative + friction, release = conservative − friction, blended by the
    Dahl state. Below d = 0 the slider rests on its top stop: over ``SEAT_MM`` of probe travel the
    load goes from the probe to the stop, and above that the probe carries nothing. The slider
    cannot go past its travel (bottom stop).
    """

    d_mm: np.ndarray
    conservative_n: np.ndarray
    friction_n: np.ndarray
    guide_friction_n: float
    seat_mm: float = SEAT_MM
    travel_mm: float = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "travel_mm", float(self.d_mm[-1]))

    def force_n(self, x_mm: np.ndarray, z: np.ndarray) -> np.ndarray:
        x = np.asarray(x_mm, dtype=float)
        d = np.clip(x, 0.0, self.travel_mm)
        friction = np.interp(d, self.d_mm, self.friction_n) + self.guide_friction_n
        force = np.interp(d, self.d_mm, self.conservative_n) + np.asarray(z) * friction
        return force * np.clip((x + self.seat_mm) / self.seat_mm, 0.0, 1.0)


def dahl_state(x_mm: np.ndarray, z0: float = -1.0, length_mm: float = DAHL_LENGTH_MM) -> np.ndarray:
    """Friction direction state along a path of positions (exact step of Dahl's model)."""
    steps = np.diff(np.asarray(x_mm, dtype=float))
    gains = (1.0 - np.exp(-np.abs(steps) / length_mm)).tolist()
    signs = np.sign(steps).tolist()
    out = [z0]
    z = z0
    for gain, sign in zip(gains, signs):
        z += (sign - z) * gain
        out.append(z)
    return np.asarray(out)


def contact_states(x_mm: np.ndarray, close_mm: float, open_mm: float, closed: bool = False) -> bytes:
    """The key tester's switch along a path: closes above close_mm, opens below open_mm."""
    out = bytearray(len(x_mm))
    for i, x in enumerate(np.asarray(x_mm, dtype=float).tolist()):
        if closed:
            closed = x >= open_mm
        else:
            closed = x > close_mm
        out[i] = closed
    return bytes(out)
