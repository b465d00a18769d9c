"""Fabrication checks (warnings, never errors): walls too thin to laser cut in 3 mm POM.

The slider body is drawn as a polygon in a common frame: x across the slider, s along it.
Single-sided sliders are taken as ``SINGLE_BODY_MM`` wide behind the profile; a double-sided
slider spans between its left and right profiles (straight edges 13.8 mm apart, as in the
sandbox). A morphological opening with a disc of diameter ``MIN_WALL_MM`` removes every part
of the body narrower than that; removed pieces larger than a sharp corner's sliver are
reported with their s range. The deflection limit (4 mm) is checked by the estimator, which
knows the contact.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from station.model.mechanism import Mechanism

#: The thinnest wall that survives laser cutting 3 mm POM, mm.
MIN_WALL_MM = 1.0
#: Assumed body width behind a single-sided profile, mm.
SINGLE_BODY_MM = 8.0
#: Half the distance between a double-sided slider's straight edges, mm (sandbox P0 at x = -+6.9).
DOUBLE_HALF_WIDTH_MM = 6.9
#: Removed pieces whose extent is below this are the slivers of sharp corners, mm.
SLIVER_MM = 0.6


def _body(left: tuple, right: tuple | None) -> "object":
    from shapely.geometry import Polygon

    lp = np.asarray(left, dtype=float)
    if right is None:
        xl = -lp[:, 0]
        ring = np.column_stack([xl, lp[:, 1]])
        back = np.array([[SINGLE_BODY_MM, lp[-1, 1]], [SINGLE_BODY_MM, lp[0, 1]]])
        return Polygon(np.vstack([ring, back])).buffer(0)
    rp = np.asarray(right, dtype=float)
    xl = -DOUBLE_HALF_WIDTH_MM - lp[:, 0]
    xr = DOUBLE_HALF_WIDTH_MM + rp[:, 0]
    ring = np.vstack([np.column_stack([xl, lp[:, 1]]), np.column_stack([xr, rp[:, 1]])[::-1]])
    return Polygon(ring).buffer(0)


@lru_cache(maxsize=256)
def _thin_ranges(left: tuple, right: tuple | None, min_wall_mm: float) -> tuple[tuple[str, float, float], ...]:
    import shapely

    body = _body(left, right)
    r = min_wall_mm / 2
    opened = body.buffer(-r, quad_segs=16).buffer(r, quad_segs=16)
    thin = body.difference(opened.buffer(1e-9))
    pieces = getattr(thin, "geoms", [thin])
    out = []
    for piece in pieces:  # a handful of pieces per profile, once per profile
        if piece.is_empty or piece.area < 1e-4:
            continue
        coords = np.asarray(piece.exterior.coords)
        depth = float(np.max(shapely.distance(opened, shapely.points(coords)))) if not opened.is_empty else np.inf
        if depth < SLIVER_MM / 2:
            continue  # the rounding sliver of a sharp but cuttable corner
        x0, s0, x1, s1 = piece.bounds
        side = "right" if right is not None and (x0 + x1) / 2 > 0 else "left"
        out.append((side, round(s0, 2), round(s1, 2)))
    return tuple(sorted(out))


def thin_wall_ranges(mech: Mechanism, min_wall_mm: float = MIN_WALL_MM) -> tuple[tuple[str, float, float], ...]:
    """(side, s_from, s_to) where the slider has features thinner than ``min_wall_mm`` (mm)."""
    right = None
    if mech.sides == "double":
        right = mech.profiles["right"].points
    return _thin_ranges(mech.left.points, right, float(min_wall_mm))


def check_mechanism(mech: Mechanism, min_wall_mm: float = MIN_WALL_MM) -> list[str]:
    """Human-readable fabrication warnings for ``mech``."""
    return [
        f"{side} profile has a feature thinner than the {min_wall_mm:g} mm minimum wall for 3 mm POM "
        f"at s = {a:g}-{b:g} mm"
        for side, a, b in thin_wall_ranges(mech, min_wall_mm)
    ]
