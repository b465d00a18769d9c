"""Sensor calibrations: ADC counts -> volts -> force (N); wiper/supply ratio -> displacement (mm).

The ADS1115 runs at gain 2/3: full scale +/-6.144 V over +/-32768 counts. The Vernier
Dual-Range Force Sensor's 0-5 V output (BTA pin 6) maps to force linearly; its stock
calibrations are -4.9 N/V with 12.25 N intercept (+/-10 N range) and -24.5 N/V with 61.25 N
(+/-50 N range, proportional; Vernier does not publish it). The slide pot is read
ratiometrically, wiper (A1) over its own supply (A2), so supply drift cancels.

Everything here is pure: frozen dataclasses and functions of arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from datetime import date
from typing import Any, Mapping

import numpy as np

from station.errors import CalibrationError

FULL_SCALE_V = 6.144
COUNTS_FULL_SCALE = 32768
VOLTS_PER_COUNT = FULL_SCALE_V / COUNTS_FULL_SCALE
STANDARD_GRAVITY = 9.80665

#: range_n -> (slope N/V, intercept N) of the Vernier stock calibrations
VERNIER_STOCK: dict[int, tuple[float, float]] = {10: (-4.9, 12.25), 50: (-24.5, 61.25)}

#: The virtual rig's nominal pot mapping (docs/virtual-rig.md): 30 mm track, zero at 5 mm.
DEFAULT_DISP_SLOPE_MM = 30.0
DEFAULT_DISP_OFFSET_MM = -5.0

#: A supply reading below this many counts means the pot is unplugged (ratio undefined).
MIN_SUPPLY_COUNTS = 1000


def counts_to_volts(counts: np.ndarray | int) -> np.ndarray:
    """ADS1115 counts at gain 2/3 to volts."""
    return np.asarray(counts, dtype="f8") * VOLTS_PER_COUNT


def today() -> str:
    return date.today().isoformat()


@dataclass(frozen=True)
class ForceCalibration:
    """Force (N) = ``slope_n_per_v`` x volts + ``intercept_n`` for one force sensor."""

    sensor: str = "vernier-dfs"
    range_n: int = 10
    slope_n_per_v: float = -4.9
    intercept_n: float = 12.25
    method: str = "stock"
    date: str = field(default_factory=today)

    @classmethod
    def stock(cls, sensor: str = "vernier-dfs", range_n: int = 10) -> "ForceCalibration":
        """Vernier's stored calibration for the +/-10 N or +/-50 N range."""
        if range_n not in VERNIER_STOCK:
            raise CalibrationError(f"the Vernier sensor has ranges 10 and 50 N, not {range_n}")
        slope, intercept = VERNIER_STOCK[range_n]
        return cls(sensor=sensor, range_n=range_n, slope_n_per_v=slope, intercept_n=intercept)

    def force_n(self, counts: np.ndarray | int) -> np.ndarray:
        """Force (N, before tare) from A0 counts."""
        return self.slope_n_per_v * counts_to_volts(counts) + self.intercept_n

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ForceCalibration":
        return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


@dataclass(frozen=True)
class DisplacementCalibration:
    """Displacement (mm) = ``slope_mm`` x (wiper / supply) + ``offset_mm`` for one slide pot."""

    sensor: str = "slide-pot"
    slope_mm: float = DEFAULT_DISP_SLOPE_MM
    offset_mm: float = DEFAULT_DISP_OFFSET_MM
    method: str = "nominal"
    date: str = field(default_factory=today)

    def disp_mm(self, wiper_counts: np.ndarray | int, supply_counts: np.ndarray | int) -> np.ndarray:
        """Displacement (mm) from A1 (wiper) and A2 (supply) counts; NaN with no supply."""
        wiper = np.asarray(wiper_counts, dtype="f8")
        supply = np.asarray(supply_counts, dtype="f8")
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(supply >= MIN_SUPPLY_COUNTS, wiper / supply, np.nan)
        return self.slope_mm * ratio + self.offset_mm

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "DisplacementCalibration":
        return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


@dataclass(frozen=True)
class Calibration:
    """What turns a sample's counts into N and mm: both sensors and the current tare."""

    force: ForceCalibration = field(default_factory=ForceCalibration)
    displacement: DisplacementCalibration = field(default_factory=DisplacementCalibration)
    #: Force offset (N) subtracted after the sensor calibration; set by :func:`tare`.
    tare_n: float = 0.0

    def force_n(self, counts: np.ndarray | int) -> np.ndarray:
        return self.force.force_n(counts) - self.tare_n

    def disp_mm(self, wiper: np.ndarray | int, supply: np.ndarray | int) -> np.ndarray:
        return self.displacement.disp_mm(wiper, supply)

    def with_tare(self, tare_n: float) -> "Calibration":
        return replace(self, tare_n=float(tare_n))

    def to_dict(self) -> dict[str, Any]:
        return {"force": self.force.to_dict(), "displacement": self.displacement.to_dict(),
                "tare_n": self.tare_n}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Calibration":
        return cls(
            force=ForceCalibration.from_dict(d.get("force", {})),
            displacement=DisplacementCalibration.from_dict(d.get("displacement", {})),
            tare_n=float(d.get("tare_n", 0.0)),
        )


def two_point_force(
    zero_counts: np.ndarray, loaded_counts: np.ndarray, mass_kg: float, *,
    sensor: str = "vernier-dfs", range_n: int = 10, zero_mass_kg: float = 0.0,
) -> ForceCalibration:
    """Force calibration from the sensor unloaded (or under ``zero_mass_kg``) and under a
    known mass ``mass_kg`` (kg; the load is the mass times standard gravity, positive in
    the sensor's push direction). Each argument is a window of A0 counts, averaged.
    """
    if not (np.isfinite(mass_kg) and np.isfinite(zero_mass_kg) and zero_mass_kg >= 0):
        raise CalibrationError(f"masses must be finite and not negative, got {zero_mass_kg} and {mass_kg} kg")
    if not mass_kg > zero_mass_kg:
        raise CalibrationError(f"the known mass ({mass_kg} kg) must exceed the zero mass ({zero_mass_kg} kg)")
    v0 = float(np.mean(counts_to_volts(zero_counts)))
    v1 = float(np.mean(counts_to_volts(loaded_counts)))
    if not (np.isfinite(v0) and np.isfinite(v1)):
        raise CalibrationError(f"the sensor readings are not numbers ({v0} V, {v1} V)")
    if abs(v1 - v0) < 0.005:
        raise CalibrationError(
            f"the sensor output barely changed with the mass ({v0:.4f} V -> {v1:.4f} V): "
            "is the mass on the sensor, and the sensor plugged in?"
        )
    f0, f1 = zero_mass_kg * STANDARD_GRAVITY, mass_kg * STANDARD_GRAVITY
    slope = (f1 - f0) / (v1 - v0)
    return ForceCalibration(sensor=sensor, range_n=range_n, slope_n_per_v=slope,
                            intercept_n=f0 - slope * v0, method=f"two-point {mass_kg:g} kg")


def two_point_displacement(
    ratio_a: float, disp_a_mm: float, ratio_b: float, disp_b_mm: float, *, sensor: str = "slide-pot",
) -> DisplacementCalibration:
    """Displacement calibration from the pot ratio (wiper/supply) at two known positions (mm)."""
    if not np.all(np.isfinite([ratio_a, disp_a_mm, ratio_b, disp_b_mm])):
        raise CalibrationError(
            f"positions and ratios must be numbers, got {disp_a_mm}:{ratio_a} and {disp_b_mm}:{ratio_b}")
    if abs(ratio_b - ratio_a) < 1e-3:
        raise CalibrationError(
            f"the two positions read the same pot ratio ({ratio_a:.4f} vs {ratio_b:.4f}): "
            "move the slider between the two readings"
        )
    if disp_a_mm == disp_b_mm:
        raise CalibrationError("the two known positions must differ")
    slope = (disp_b_mm - disp_a_mm) / (ratio_b - ratio_a)
    return DisplacementCalibration(sensor=sensor, slope_mm=slope, offset_mm=disp_a_mm - slope * ratio_a,
                                   method=f"two-point {disp_a_mm:g}/{disp_b_mm:g} mm")


def pot_ratio(wiper_counts: np.ndarray, supply_counts: np.ndarray) -> float:
    """Mean wiper/supply ratio of a window of samples."""
    supply = np.asarray(supply_counts, dtype="f8")
    if not len(supply) or np.mean(supply) < MIN_SUPPLY_COUNTS:
        raise CalibrationError("the pot supply (A2) reads near zero: is the slide pot plugged in?")
    return float(np.mean(np.asarray(wiper_counts, dtype="f8") / supply))


@dataclass(frozen=True)
class Tare:
    """Result of a tare: the force offset and how quiet the window was."""

    offset_n: float
    sd_n: float
    span_n: float
    n_samples: int


def tare(force_n: np.ndarray, *, max_sd_n: float = 0.02, max_span_n: float = 0.1, min_samples: int = 10) -> Tare:
    """Force offset (N) from a quiet window of calibrated, untared forces.

    Refused with :class:`CalibrationError`, giving the numbers, when the window is too short
    or not quiet (standard deviation above ``max_sd_n`` or peak-to-peak above ``max_span_n``):
    something touches the sensor.
    """
    f = np.asarray(force_n, dtype="f8")
    f = f[np.isfinite(f)]
    if len(f) < min_samples:
        raise CalibrationError(f"tare needs at least {min_samples} samples, got {len(f)}")
    sd, span = float(np.std(f)), float(np.ptp(f))
    if sd > max_sd_n or span > max_span_n:
        raise CalibrationError(
            f"force not quiet enough to tare: SD {sd:.3f} N (max {max_sd_n:g}), "
            f"span {span:.3f} N (max {max_span_n:g}) over {len(f)} samples; "
            "let go of the slider and try again"
        )
    return Tare(offset_n=float(np.mean(f)), sd_n=sd, span_n=span, n_samples=len(f))
