"""A Shape-Haptics mechanism: slider profile(s), side and base springs, the sandbox's parameters.

Single-sided: one profile (LEFT) against one side spring. Double-sided: a LEFT and a RIGHT
profile, each against its own spring; ``symmetric`` makes RIGHT the mirror image of LEFT (same
(u, s) points). Both sides are expressed in the same (u, s) frame (the sandbox mirrors RIGHT
onto the LEFT arm), so a profile file is valid on either side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Mapping

from station.errors import ProfileError, UsageError
from station.model import geometry
from station.model.geometry import Arm, sandbox_arm
from station.model.profile import Profile, profile_length_mm
from station.model.springs import BASE_FACTOR, SIDE_FACTOR

#: The side spring's maximum deflection (paper: 4 mm), mm.
MAX_DEFLECTION_MM = 4.0
#: Side spring model parameters written by ``to_dict`` only when they differ from the sandbox's.
_GEOMETRY_FIELDS = frozenset({"side_ring_mm", "side_length_mm", "side_throw_mm", "side_arm_thickness_mm", "side_angle_deg"})


@dataclass(frozen=True)
class Mechanism:
    """Everything the estimator needs about one mechanism (frozen, JSON-able).

    Dimensions in mm. ``side_factor``/``base_factor`` multiply the FEA slopes (the paper's
    0.57 and 0.49); a lab-calibrated spring table passed to the estimator overrides them.
    ``kerf_mm`` moves the cut edge toward the slider interior (-u) by that much (used by the
    ``exact`` mode; the ``sandbox`` mode ignores it, as the sandbox does).
    ``side_preload_mm`` is how far the arm's apex reaches into a straight profile at rest;
    None means the sandbox's 1.0 mm (single) or 0.9 mm (double: the slider tolerance is lost).
    ``side_ring_mm``, ``side_length_mm``, ``side_throw_mm``, ``side_arm_thickness_mm`` and
    ``side_angle_deg`` are the sandbox's side spring model parameters (they shape the arm;
    the angle is also its rotation range); the ring thickness sets only the coefficient.
    """

    left: Profile
    right: Profile | None = None
    symmetric: bool = False
    base_spring: bool = True
    side_thickness_mm: float = 1.2
    base_width_mm: float = 20.0
    base_thickness_mm: float = 1.4
    base_preload_mm: float = 1.0
    travel_mm: float = 10.0
    side_factor: float = SIDE_FACTOR
    base_factor: float = BASE_FACTOR
    kerf_mm: float = 0.0
    side_preload_mm: float | None = None
    max_deflection_mm: float = MAX_DEFLECTION_MM
    side_ring_mm: float = geometry.RING_MM
    side_length_mm: float = geometry.LENGTH_MM
    side_throw_mm: float = geometry.THROW_MM
    side_arm_thickness_mm: float = geometry.ARM_THICKNESS_MM
    side_angle_deg: float = geometry.MAX_ANGLE_DEG
    name: str | None = field(default=None)

    def __post_init__(self) -> None:
        if not isinstance(self.left, Profile) or (self.right is not None and not isinstance(self.right, Profile)):
            raise UsageError("a mechanism's left/right must be Profile objects")
        if self.symmetric and self.right is not None:
            raise UsageError("a symmetric mechanism mirrors its left profile; give either a right profile or symmetric, not both")
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise UsageError(f"mechanism parameter {f.name} must be a finite number")
        if not 0 < self.travel_mm <= 40:
            raise UsageError(f"travel must be in (0, 40] mm, got {self.travel_mm:g}")
        for fname in ("side_factor", "base_factor", "side_thickness_mm", "base_width_mm", "base_thickness_mm"):
            if getattr(self, fname) <= 0:
                raise UsageError(f"{fname} must be positive, got {getattr(self, fname):g}")
        if not 0 <= self.kerf_mm < 1.0:
            raise UsageError(f"kerf must be in [0, 1) mm, got {self.kerf_mm:g}")
        if self.base_preload_mm < 0:
            raise UsageError("base preload must not be negative")
        if self.side_preload_mm is not None and not -4.0 < self.side_preload_mm < 4.0:
            raise UsageError("side preload must be within +-4 mm")
        self.arm()  # validates the side spring geometry
        length = self.profile_length_mm
        for side, prof in self.profiles.items():
            if abs(prof.length_mm - length) > 1e-6:
                raise ProfileError(
                    f"{side} profile {prof.name!r} is {prof.length_mm:g} mm long but this slider needs "
                    f"{length:g} mm (base buffer 4.5 + travel {self.travel_mm:g} + top buffer 2)"
                )

    @property
    def sides(self) -> str:
        """"single" or "double"."""
        return "double" if (self.right is not None or self.symmetric) else "single"

    @property
    def profiles(self) -> dict[str, Profile]:
        """side name -> profile in the common (u, s) frame."""
        if self.sides == "single":
            return {"left": self.left}
        return {"left": self.left, "right": self.right if self.right is not None else self.left}

    @property
    def profile_length_mm(self) -> float:
        return profile_length_mm(self.travel_mm)

    @property
    def label(self) -> str:
        """A display name: ``name``, or the profile name(s)."""
        if self.name:
            return self.name
        if self.right is not None:
            return f"{self.left.name}|{self.right.name}"
        return self.left.name

    def arm(self) -> Arm:
        """The side spring arm (both sides use the LEFT arm, as the sandbox does)."""
        double = self.sides == "double"
        preload = (1.0 if self.side_preload_mm is None else self.side_preload_mm + (0.1 if double else 0.0))
        try:
            return sandbox_arm(
                double,
                ring_mm=self.side_ring_mm,
                length_mm=self.side_length_mm,
                throw_mm=self.side_throw_mm,
                arm_thickness_mm=self.side_arm_thickness_mm,
                angle_deg=self.side_angle_deg,
                preload_mm=preload,
            )
        except ValueError as exc:
            raise UsageError(f"side spring geometry: {exc}") from exc

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able description (stored in every run file)."""
        out: dict[str, Any] = {"schema": "station-mechanism", "version": 1, "sides": self.sides}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _GEOMETRY_FIELDS and value == f.default:
                continue  # the sandbox's side spring: omitted, so dicts of earlier runs stay equal
            out[f.name] = value.to_dict() if isinstance(value, Profile) else value
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Mechanism":
        """Inverse of :meth:`to_dict`; unknown keys are ignored, missing ones take defaults."""
        if not isinstance(d, Mapping) or "left" not in d:
            raise UsageError("a mechanism description needs at least a \"left\" profile")
        names = {f.name for f in fields(cls)}
        kwargs: dict[str, Any] = {}
        for key, value in d.items():
            if key not in names:
                continue
            if key in ("left", "right"):
                kwargs[key] = None if value is None else Profile.from_dict(value)
            elif key in ("symmetric", "base_spring"):
                kwargs[key] = bool(value)
            elif key == "name":
                kwargs[key] = None if value is None else str(value)
            elif value is None:
                kwargs[key] = None
            else:
                try:
                    kwargs[key] = float(value)
                except (TypeError, ValueError) as exc:
                    raise UsageError(f"mechanism parameter {key} is not a number: {value!r}") from exc
        return cls(**kwargs)
