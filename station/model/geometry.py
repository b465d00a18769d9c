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

#: The sandbox's arm, single-sided (1.0 mm side preload): (u_mm, s_mm).
_SINGLE = {
    "pivot": (7.026060429977008, 20.799999999999997),
    "root": (6.000000000000002, 17.98092213764227),
    "tip_start": (1.993844463807818, 8.059192559598095),
    "apex": (-1.0, 6.787620569293459),
    "tip_end": (1.1008580709380915, 1.8412688464805456),
}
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


def sandbox_arm(double_sided: bool = False) -> Arm:
    """The sandbox's default arm for a single- or double-sided slider."""
    off = DOUBLE_OFFSET_MM if double_sided else 0.0
    return Arm(**{k: (u + off, s) for k, (u, s) in _SINGLE.items()})
