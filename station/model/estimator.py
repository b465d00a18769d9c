"""The built-in FD estimator: ``estimate(mechanism, mode=...) -> Estimate``.

Two modes (``docs/estimator.md`` lists every difference):

- ``sandbox`` (default) reproduces the published Shape-Haptics sandbox: corner rounding
  (R = 0.3 mm), the sampled 12-level bisection and first-sample contact scan, 3-sample
  averaging of the force ratios, friction 0.2.
- ``exact`` is the paper's algorithm on the exact geometry: the true first contact between
  the continuous arm tip and the cut edge (the profile moved by ``kerf_mm``, its corners
  filleted like the sandbox's, R = 0.3 mm, or sharp with ``corner_radius_mm=0``), no
  averaging, friction 0.21 (the paper's text).

Forces are in N, displacements in mm. For each side the spring force is
``k_side * deflection``; resolved along the slider with ``ratio_force = sin(phi) * r`` and the
friction with ``ratio_friction = |cos(phi)| * r``, where phi is the profile's slope angle at
the contact and r = |sin| of the angle between the arm's lever and the profile normal.
``forward = base + sum(force + friction)``, ``reverse = base + sum(force - friction)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from station.errors import EstimatorError
from station.model import springs
from station.model._path import ROUND_R_MM
from station.model._sandbox import CONTACT, EXCEED, NO_CONTACT, Contact, sandbox_contact
from station.model.mechanism import Mechanism

Mode = Literal["sandbox", "exact"]
MODES: tuple[str, ...] = ("sandbox", "exact")
#: Friction coefficients: the sandbox's constant and the paper's (POM dynamic friction).
SANDBOX_FRICTION = 0.2
PAPER_FRICTION = 0.21
DEFAULT_STEP_MM = 0.2
STATUS_NAMES = ("contact", "no_contact", "exceed")


@dataclass(frozen=True, eq=False)
class SideEstimate:
    """One side's contribution, per displacement sample.

    ``force_n`` is the side's force along the slider (positive resists pressing),
    ``friction_n`` its friction magnitude; ``deflection_mm`` the side spring's deflection,
    ``angle_deg`` the arm's rotation; ``contact_u_mm``/``contact_s_mm`` the contact point on
    the undisplaced profile (NaN without contact); ``status`` "contact"/"no_contact"/"exceed".
    """

    force_n: np.ndarray
    friction_n: np.ndarray
    deflection_mm: np.ndarray
    angle_deg: np.ndarray
    contact_u_mm: np.ndarray
    contact_s_mm: np.ndarray
    ratio_force: np.ndarray
    ratio_friction: np.ndarray
    status: tuple[str, ...]

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "force_n": _floats(self.force_n),
            "friction_n": _floats(self.friction_n),
            "deflection_mm": _floats(self.deflection_mm),
            "angle_deg": _floats(self.angle_deg),
            "contact_u_mm": _floats(self.contact_u_mm),
            "contact_s_mm": _floats(self.contact_s_mm),
            "status": list(self.status),
        }


@dataclass(frozen=True, eq=False)
class Estimate:
    """An estimated FD curve: forward (press) and reverse (release) force per displacement."""

    name: str
    mode: str
    d_mm: np.ndarray
    forward_n: np.ndarray
    reverse_n: np.ndarray
    base_n: np.ndarray
    status: tuple[str, ...]
    sides: dict[str, SideEstimate]
    sticking_mm: tuple[tuple[float, float], ...]
    warnings: tuple[str, ...]
    friction: float
    k_side_n_per_mm: float
    k_base_n_per_mm: float
    mechanism: Mechanism | None = field(default=None, repr=False)

    @property
    def peak_n(self) -> float:
        return float(np.max(self.forward_n)) if len(self.forward_n) else 0.0

    def to_json_dict(self, *, sides: bool = False) -> dict[str, Any]:
        """The ``station estimate --format json`` object (``sides=True``: as ``--detail``)."""
        out: dict[str, Any] = {
            "name": self.name,
            "mode": self.mode,
            "d_mm": _floats(self.d_mm),
            "forward_n": _floats(self.forward_n),
            "reverse_n": _floats(self.reverse_n),
            "base_n": _floats(self.base_n),
            "status": list(self.status),
            "sticking_mm": [list(r) for r in self.sticking_mm],
            "warnings": list(self.warnings),
            "friction": self.friction,
            "k_side_n_per_mm": self.k_side_n_per_mm,
            "k_base_n_per_mm": self.k_base_n_per_mm,
        }
        if sides:
            out["sides"] = {k: v.to_json_dict() for k, v in self.sides.items()}
        return out


def _floats(a: np.ndarray) -> list[float | None]:
    return [None if not math.isfinite(x) else float(x) for x in np.asarray(a, dtype=float).tolist()]


def displacements(travel_mm: float, step_mm: float) -> np.ndarray:
    """d_i = i * step for i = 0..travel/step (the sandbox's i * (1/5) for step 0.2), mm."""
    if not (math.isfinite(step_mm) and step_mm > 0):
        raise EstimatorError(f"step must be a positive number of mm, got {step_mm!r}")
    n = travel_mm / step_mm
    count = round(n)
    if abs(n - count) > 1e-6 * max(1.0, n):
        raise EstimatorError(f"the travel ({travel_mm:g} mm) is not a whole number of steps of {step_mm:g} mm")
    if count > 100_000:
        raise EstimatorError(f"step {step_mm:g} mm gives {count + 1} samples; the limit is 100001")
    return np.arange(count + 1) * step_mm


def spring_coefficients(mech: Mechanism, table: springs.SpringTable | None = None) -> tuple[float, float]:
    """(k_side, k_base) in N/mm: a lab table's adjusted slopes, else FEA x the mechanism's factors."""
    if table is not None:
        k_side = springs.side_k(mech.side_thickness_mm, table)
        k_base = springs.base_k(mech.base_width_mm, mech.base_thickness_mm, table)
    else:
        k_side = mech.side_factor * springs.side_fea_slope(mech.side_thickness_mm)
        k_base = mech.base_factor * springs.base_fea_slope(mech.base_width_mm, mech.base_thickness_mm)
    return k_side, k_base


def _neighbour_mean(x: np.ndarray) -> np.ndarray:
    """Mean of x[i-1], x[i], x[i+1] over the neighbours that exist."""
    if len(x) < 2:
        return x.copy()
    total = x.copy()
    total[1:] += x[:-1]
    total[:-1] += x[1:]
    count = np.full(len(x), 3.0)
    count[0] = count[-1] = 2.0
    return total / count


def _ratios(mech_lever: np.ndarray, angle_deg: np.ndarray, tangent: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ratio_force, ratio_friction) from the contact tangent (unit, along s) and arm angle."""
    th = np.deg2rad(angle_deg)
    c, s = np.cos(th), np.sin(th)
    au = mech_lever[0] * c - mech_lever[1] * s
    as_ = mech_lever[0] * s + mech_lever[1] * c
    norm = np.hypot(au, as_)
    profile_ratio = np.abs(au * tangent[:, 0] + as_ * tangent[:, 1]) / norm
    return tangent[:, 0] * profile_ratio, np.abs(tangent[:, 1]) * profile_ratio


def _side(mech: Mechanism, contact: Contact, k_side: float, friction: float, average: bool) -> SideEstimate:
    arm = mech.arm()
    ok = contact.status == CONTACT
    tangent = np.where(ok[:, None], contact.tangent, 0.0)
    tangent = np.nan_to_num(tangent)
    rf, rfr = _ratios(arm.lever, contact.angle_deg, tangent)
    rf = np.where(ok, rf, 0.0)
    rfr = np.where(ok, rfr, 0.0)
    deflection = np.where(ok, arm.deflection_mm(contact.angle_deg), 0.0)
    side_f = k_side * deflection
    mrf = _neighbour_mean(rf) if average else rf
    mrfr = _neighbour_mean(rfr) if average else rfr
    return SideEstimate(
        force_n=side_f * mrf,
        friction_n=side_f * mrfr * friction,
        deflection_mm=deflection,
        angle_deg=np.where(ok, contact.angle_deg, 0.0),
        contact_u_mm=np.where(ok, contact.point[:, 0], np.nan),
        contact_s_mm=np.where(ok, contact.point[:, 1], np.nan),
        ratio_force=rf,
        ratio_friction=rfr,
        status=tuple(STATUS_NAMES[int(x)] for x in contact.status),
    )


def _runs(mask: np.ndarray, d: np.ndarray) -> tuple[tuple[float, float], ...]:
    if not mask.any():
        return ()
    edges = np.diff(np.r_[0, mask.astype(np.int8), 0])
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return tuple((float(d[a]), float(d[b])) for a, b in zip(starts, ends))


def estimate(
    mech: Mechanism,
    *,
    mode: str = "sandbox",
    step_mm: float = DEFAULT_STEP_MM,
    friction: float | None = None,
    table: springs.SpringTable | None = None,
    fabrication_checks: bool = True,
    corner_radius_mm: float | None = None,
    average: bool | None = None,
) -> Estimate:
    """Estimate the FD curve of ``mech``.

    ``friction`` defaults to 0.2 (sandbox) or 0.21 (exact); ``table`` (a lab-calibrated
    :class:`~station.model.springs.SpringTable`) replaces FEA x correction factors.
    ``corner_radius_mm`` (exact mode only) is the fillet of the cut's corners: None means the
    sandbox's R = 0.3 mm (a laser-cut edge is never sharp), 0 sharp corners. ``average``
    smooths the force ratios over the neighbouring samples as the sandbox does; None means
    on in sandbox mode, off in exact mode.
    """
    if mode not in MODES:
        raise EstimatorError(f"unknown estimator mode {mode!r}; use one of {', '.join(MODES)}")
    if corner_radius_mm is None:
        corner_radius_mm = ROUND_R_MM
    elif mode == "sandbox":
        raise EstimatorError("a corner radius applies to the exact mode only (the sandbox mode always rounds with R = 0.3 mm)")
    if not (math.isfinite(corner_radius_mm) and 0 <= corner_radius_mm <= 2.0):
        raise EstimatorError(f"corner radius must be in [0, 2] mm, got {corner_radius_mm!r}")
    if average is None:
        average = mode == "sandbox"
    if friction is None:
        friction = SANDBOX_FRICTION if mode == "sandbox" else PAPER_FRICTION
    if not (math.isfinite(friction) and 0 <= friction < 2):
        raise EstimatorError(f"friction coefficient must be in [0, 2), got {friction!r}")
    d = displacements(mech.travel_mm, step_mm)
    k_side, k_base = spring_coefficients(mech, table)
    arm = mech.arm()

    computed: dict[tuple, Contact] = {}
    sides: dict[str, SideEstimate] = {}
    for side, prof in mech.profiles.items():
        key = prof.points
        if key not in computed:  # symmetric: both sides share one computation
            if mode == "sandbox":
                computed[key] = sandbox_contact(arm, prof.array, d)
            else:
                from station.model._exact import exact_contact

                computed[key] = exact_contact(
                    arm, prof.array, d, kerf_mm=mech.kerf_mm, corner_radius_mm=corner_radius_mm
                )
        sides[side] = _side(mech, computed[key], k_side, friction, average=bool(average))

    base = (d + mech.base_preload_mm) * k_base if mech.base_spring else np.zeros_like(d)
    total_force = sum(s.force_n for s in sides.values())
    total_fric = sum(s.friction_n for s in sides.values())
    forward = base + total_force + total_fric
    reverse = base + total_force - total_fric

    codes = np.max([[STATUS_NAMES.index(x) for x in s.status] for s in sides.values()], axis=0)
    # "exceed" is worse than "no_contact", which is worse than "contact".
    status = tuple(STATUS_NAMES[c] for c in codes)
    sticking = _runs(reverse < 0, d)

    warnings: list[str] = []
    for side, s in sides.items():
        over = s.deflection_mm > mech.max_deflection_mm
        for a, b in _runs(over, d):
            warnings.append(
                f"{side} side spring deflects past its {mech.max_deflection_mm:g} mm maximum at d = {a:g}-{b:g} mm"
            )
        for a, b in _runs(np.array([x == "exceed" for x in s.status]), d):
            warnings.append(f"{side} arm cannot clear the profile even at 20 deg (exceeds the spring's range) at d = {a:g}-{b:g} mm")
        for a, b in _runs(np.array([x == "no_contact" for x in s.status]), d):
            warnings.append(f"{side} arm loses contact with the profile at d = {a:g}-{b:g} mm")
    for a, b in sticking:
        warnings.append(f"release force is below zero (the slider may stick) at d = {a:g}-{b:g} mm")
    if fabrication_checks:
        from station.model.fabrication import check_mechanism

        warnings.extend(check_mechanism(mech))

    return Estimate(
        name=mech.label,
        mode=mode,
        d_mm=d,
        forward_n=forward,
        reverse_n=reverse,
        base_n=base,
        status=status,
        sides=sides,
        sticking_mm=sticking,
        warnings=tuple(dict.fromkeys(warnings)),
        friction=float(friction),
        k_side_n_per_mm=k_side,
        k_base_n_per_mm=k_base,
        mechanism=mech,
    )


__all__ = [
    "CONTACT",
    "EXCEED",
    "NO_CONTACT",
    "Estimate",
    "SideEstimate",
    "displacements",
    "estimate",
    "spring_coefficients",
]
