"""Parametric profiles: flat, bump, triangle, sawtooth, detent, notch, wave and ramp.

Every generator returns a validated :class:`~station.model.profile.Profile` of length
``length_mm`` (default 16.5 mm: base buffer 4.5 + travel 10 + top buffer 2). The arm tip
touches the profile at about s = 6.3 + d mm for displacement d, so the features sit by default
in s = 6.5-15.5 mm, where the travel sweeps them. Heights are u offsets in mm (positive:
toward the arm, felt as a bump; negative: into the slider, felt as a detent). Curved shapes are
sampled every ``step_mm``; the sandbox keeps such dense vertices unrounded.
"""

from __future__ import annotations

import math

import numpy as np

from station.errors import ProfileError
from station.model.profile import BASE_BUFFER_MM, DEFAULT_LENGTH_MM, Profile

FEATURE_START_MM = 6.5
FEATURE_END_MM = 15.5


def _build(points: list[tuple[float, float]], name: str, length_mm: float) -> Profile:
    if not points or points[0] != (0.0, 0.0):
        points = [(0.0, 0.0), *points]
    if points[-1][1] < length_mm - 1e-9:
        points.append((0.0, length_mm))
    return Profile.validated(points, name=name, length_mm=length_mm)


def _check_span(start_mm: float, end_mm: float, length_mm: float) -> None:
    if not (0.0 < start_mm < end_mm < length_mm):
        raise ProfileError(
            f"feature span {start_mm:g}-{end_mm:g} mm must lie strictly inside 0-{length_mm:g} mm"
        )


def _sampled(
    f, start_mm: float, end_mm: float, step_mm: float, name: str, length_mm: float
) -> Profile:
    _check_span(start_mm, end_mm, length_mm)
    if step_mm <= 0:
        raise ProfileError("step_mm must be positive")
    n = max(2, int(math.ceil((end_mm - start_mm) / step_mm)) + 1)
    s = np.linspace(start_mm, end_mm, n)
    u = f((s - start_mm) / (end_mm - start_mm))
    u[0] = u[-1] = 0.0
    pts = [(0.0, 0.0)]
    pts += [(float(a), float(b)) for a, b in zip(np.round(u, 12), s)]
    return _build(pts, name, length_mm)


def flat(length_mm: float = DEFAULT_LENGTH_MM, name: str = "flat") -> Profile:
    """The sandbox's untouched straight profile (vertices at 0, 4.5, L-2, L)."""
    return _build(
        [(0.0, 0.0), (0.0, BASE_BUFFER_MM), (0.0, length_mm - 2.0), (0.0, length_mm)], name, length_mm
    )


def triangle(
    start_mm: float = 10.0,
    end_mm: float = 13.0,
    height_mm: float = 1.0,
    apex_mm: float | None = None,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "triangle",
) -> Profile:
    """A triangular bump (negative height: a V notch) from start to end, apex at ``apex_mm``."""
    _check_span(start_mm, end_mm, length_mm)
    apex = (start_mm + end_mm) / 2 if apex_mm is None else apex_mm
    if not start_mm < apex < end_mm:
        raise ProfileError("the triangle's apex must lie between its start and end")
    return _build([(0.0, start_mm), (height_mm, apex), (0.0, end_mm)], name, length_mm)


def bump(
    center_mm: float = 11.0,
    width_mm: float = 4.0,
    height_mm: float = 1.0,
    step_mm: float = 0.1,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "bump",
) -> Profile:
    """A smooth raised-cosine bump of the given base width and height."""
    return _sampled(
        lambda x: height_mm * 0.5 * (1 - np.cos(2 * np.pi * x)),
        center_mm - width_mm / 2, center_mm + width_mm / 2, step_mm, name, length_mm,
    )


def detent(
    center_mm: float = 11.0,
    width_mm: float = 2.0,
    depth_mm: float = 0.6,
    step_mm: float = 0.1,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "detent",
) -> Profile:
    """A smooth raised-cosine valley of the given width and depth (u < 0): the arm clicks in."""
    return bump(center_mm, width_mm, -abs(depth_mm), step_mm, length_mm, name)


def notch(
    center_mm: float = 11.0,
    width_mm: float = 1.5,
    depth_mm: float = 0.6,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "notch",
) -> Profile:
    """A sharp V notch of the given width and depth (u < 0)."""
    return triangle(
        center_mm - width_mm / 2, center_mm + width_mm / 2, -abs(depth_mm), None, length_mm, name
    )


def sawtooth(
    start_mm: float = FEATURE_START_MM,
    end_mm: float = FEATURE_END_MM,
    teeth: int = 4,
    height_mm: float = 0.8,
    drop_mm: float = 0.6,
    rising: bool = True,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "sawtooth",
) -> Profile:
    """``teeth`` teeth: a slow ramp up to ``height_mm`` and a fast drop over ``drop_mm``.

    ``rising=False`` mirrors the teeth along s (fast rise, slow fall): the ratchet reversed.
    """
    _check_span(start_mm, end_mm, length_mm)
    if teeth < 1:
        raise ProfileError("a sawtooth needs at least one tooth")
    pitch = (end_mm - start_mm) / teeth
    if not 0 < drop_mm < pitch:
        raise ProfileError(f"the drop ({drop_mm:g} mm) must be shorter than the tooth pitch ({pitch:g} mm)")
    pts: list[tuple[float, float]] = [(0.0, start_mm)]
    for k in range(teeth):
        s0 = start_mm + k * pitch
        crest = s0 + (pitch - drop_mm if rising else drop_mm)
        pts += [(height_mm, crest), (0.0, s0 + pitch)]
    return _build(pts, name, length_mm)


def wave(
    start_mm: float = FEATURE_START_MM,
    end_mm: float = FEATURE_END_MM,
    periods: int = 3,
    amplitude_mm: float = 0.5,
    step_mm: float = 0.1,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "wave",
) -> Profile:
    """A sine wave of ``periods`` full periods and the given amplitude (u in +-amplitude)."""
    if periods < 1:
        raise ProfileError("a wave needs at least one period")
    return _sampled(
        lambda x: amplitude_mm * np.sin(2 * np.pi * periods * x), start_mm, end_mm, step_mm, name, length_mm
    )


def ramp(
    start_mm: float = FEATURE_START_MM,
    end_mm: float = 14.0,
    height_mm: float = 1.5,
    drop_mm: float = 1.0,
    length_mm: float = DEFAULT_LENGTH_MM,
    name: str = "ramp",
) -> Profile:
    """A straight ramp up to ``height_mm`` at ``end_mm``, then back to u = 0 over ``drop_mm``."""
    _check_span(start_mm, end_mm + drop_mm, length_mm)
    return _build([(0.0, start_mm), (height_mm, end_mm), (0.0, end_mm + drop_mm)], name, length_mm)


#: name -> generator, for the CLI and the demo batch.
GENERATORS = {
    "flat": flat,
    "bump": bump,
    "triangle": triangle,
    "sawtooth": sawtooth,
    "detent": detent,
    "notch": notch,
    "wave": wave,
    "ramp": ramp,
}
