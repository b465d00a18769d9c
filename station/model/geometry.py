"""The side spring's arm in the (u, s) profile frame, and its rigid rotation about the pivot.

The arm is the sandbox's abstraction of the side spring (paper Fig. "algo" A): a rigid
polyline pivot -> arm root -> tip_start -> apex -> tip_end that rotates about the pivot (the
ring centre). Rotating by +theta moves the tip outward (+u); theta is limited to [0, 20] deg.
The coordinates are the published sandbox's defaults relative to P0 (the profile's s = 0
end); they do not depend on whether the base spring is fitted. A double-sided slider loses
the 0.1 mm slider tolerance, so its arms sit 0.1 mm further out (0.9 mm side preload).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The sandbox's side spring parameters (SIDE_PARAM) and the fixed tip height of its model.
RING_MM = 6.0
LENGTH_MM = 13.0
THROW_MM = 7.0
ARM_THICKNESS_MM = 1.5
TIP_HEIGHT_MM = 2.3
#: s of the ring centre (the pivot) relative to P0, the same single and double, spring on or off.
PIVOT_S_MM = 20.8
#: Double-sided sliders lose the slider tolerance (0.1 mm) of side preload.
DOUBLE_OFFSET_MM = 0.1
#: The arm's rotation range, degrees (sandbox ``side.angle``).
MAX_ANGLE_DEG = 20.0
#: Tip samples (sandbox SPRING_SAMPLING_DENSITY + 1) and the bisection's subsampling.
TIP_SAMPLES = 252
TIP_SUBSAMPLING = 4


@dataclass(frozen=True)
class Arm:
    """Arm points in the (u, s) frame, mm, at rest (theta = 0)."""

    pivot: tuple[float, float]
    root: tuple[float, float]
    tip_start: tuple[float, float]
    apex: tuple[float, float]
    tip_end: tuple[float, float]
    max_angle_deg: float = MAX_ANGLE_DEG

    @property
    def preload_mm(self) -> float:
        """How far the apex reaches into a straight profile at rest, mm."""
        return -self.apex[0]

    @property
    def tip(self) -> np.ndarray:
        """The contact polyline tip_start -> apex -> tip_end, (3, 2)."""
        return np.array([self.tip_start, self.apex, self.tip_end], dtype=float)

    @property
    def lever(self) -> np.ndarray:
        """tip_end - pivot, (2,): the vector whose u change under rotation is the deflection."""
        return np.subtract(self.tip_end, self.pivot)

    def tip_samples(self, n: int = TIP_SAMPLES) -> np.ndarray:
        """``n`` points equally spaced by arc length along the tip, both ends included, (n, 2)."""
        tip = self.tip
        seg = np.hypot(*np.diff(tip, axis=0).T)
        total = seg.sum()
        offsets = np.arange(n) * (total / (n - 1))
        out = np.empty((n, 2))
        first = offsets < seg[0]
        t1 = offsets[first] / seg[0]
        out[first] = tip[0] + t1[:, None] * (tip[1] - tip[0])
        t2 = np.clip((offsets[~first] - seg[0]) / seg[1], 0.0, 1.0)
        out[~first] = tip[1] + t2[:, None] * (tip[2] - tip[1])
        return out

    def outline(self, angle_deg: float = 0.0) -> np.ndarray:
        """All five arm points rotated by ``angle_deg``, (5, 2), for drawings."""
        pts = np.array([self.pivot, self.root, self.tip_start, self.apex, self.tip_end])
        return rotate(pts, self.pivot, np.deg2rad(angle_deg))

    def deflection_mm(self, angle_deg: np.ndarray | float) -> np.ndarray:
        """|delta u| of tip_end after rotating by ``angle_deg`` (the spring's deflection), mm."""
        th = np.deg2rad(np.asarray(angle_deg, dtype=float))
        lu, ls = self.lever
        return np.abs(lu * np.cos(th) - ls * np.sin(th) - lu)


def rotate(points: np.ndarray, pivot: tuple[float, float], theta_rad: np.ndarray | float) -> np.ndarray:
    """Rotate (..., 2) points about ``pivot`` by ``theta_rad`` (broadcast), counter-clockwise in (u, s)."""
    c, s = np.cos(theta_rad), np.sin(theta_rad)
    du = points[..., 0] - pivot[0]
    ds = points[..., 1] - pivot[1]
    return np.stack((pivot[0] + du * c - ds * s, pivot[1] + du * s + ds * c), axis=-1)


def side_spring_arm(
    *,
    ring_mm: float = RING_MM,
    length_mm: float = LENGTH_MM,
    throw_mm: float = THROW_MM,
    arm_thickness_mm: float = ARM_THICKNESS_MM,
    angle_deg: float = MAX_ANGLE_DEG,
    preload_mm: float = 1.0,
    pivot_s_mm: float = PIVOT_S_MM,
) -> Arm:
    """The arm of the sandbox's parametric side spring, placed in the (u, s) frame.

    Follows the sandbox's side spring model: a ring of diameter ``ring_mm`` whose end (at
    ``angle_deg`` past the bottom) is the arm root, an arm of ``length_mm`` set at the angle
    that gives the tip a ``throw_mm`` offset, a 2.3 mm high tip with 45 deg flanks, the last
    flank extended by ``arm_thickness_mm``. ``angle_deg`` is also the arm's rotation range.
    The apex sits ``preload_mm`` inside the straight profile; the pivot at ``pivot_s_mm``.
    The defaults reproduce the sandbox's arm to 1e-14 mm; other values follow the same model,
    with the placement along s (pivot fixed) an assumption.
    """
    th = TIP_HEIGHT_MM
    r = ring_mm / 2
    a = np.deg2rad(angle_deg)
    reach = np.hypot(th, length_mm)
    if not (0 < throw_mm < reach and r > 0 and length_mm > th and arm_thickness_mm >= 0 and 0 < angle_deg < 90):
        raise ValueError("side spring parameters out of the model's range")
    delta = np.arcsin(throw_mm / reach) - np.arctan(th / length_mm)
    sd, cd = np.sin(delta), np.cos(delta)
    centre = np.array([r, -r])
    root = np.array([r + r * np.sin(a), -r + r * np.cos(a)])
    tip_start = root + (length_mm - th) * np.array([sd, cd])
    apex = root + np.array([length_mm * sd + th * cd, length_mm * cd - th * sd])
    tip_end_raw = root + (length_mm + th) * np.array([sd, cd])
    tip_end = apex + (tip_end_raw - apex) * ((th + arm_thickness_mm) / th)
    # Spring frame (Paper.js, y down) -> (u, s): u = x0 - x with the apex at u = -preload,
    # s = pivot_s - (y - y_centre) (a point reflection of the Paper frame, as for LEFT).
    x0 = apex[0] - preload_mm
    pts = {"pivot": centre, "root": root, "tip_start": tip_start, "apex": apex, "tip_end": tip_end}
    return Arm(
        **{k: (float(x0 - p[0]), float(pivot_s_mm - (p[1] - centre[1]))) for k, p in pts.items()},
        max_angle_deg=float(angle_deg),
    )


def sandbox_arm(double_sided: bool = False, **side_spring) -> Arm:
    """The sandbox's arm for a single- or double-sided slider (side spring parameters optional).

    A double-sided slider loses the 0.1 mm slider tolerance of side preload.
    """
    preload = side_spring.pop("preload_mm", 1.0) - (DOUBLE_OFFSET_MM if double_sided else 0.0)
    return side_spring_arm(preload_mm=preload, **side_spring)
