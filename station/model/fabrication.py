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
    if not opened.is_empty:
        # A removed piece's outline is made of the body's own vertices and of points on the
        # opened shape's edge (distance ~0), so its depth is that of its deepest body vertex:
        # when no body vertex lies SLIVER_MM / 2 from the opened shape, no piece is reported
        # and the (costly) difference is not needed.
        vertices = shapely.points(shapely.get_coordinates(body))
        if float(np.max(shapely.distance(opened, vertices))) < SLIVER_MM / 2:
            return ()
    thin = body.difference(opened.buffer(1e-9))
    # All pieces at once (shapely's array functions): one GEOS call per step, not per piece.
    pieces = shapely.get_parts(thin)
    pieces = pieces[~shapely.is_empty(pieces)]
    pieces = pieces[shapely.area(pieces) >= 1e-4]
    if not len(pieces):
        return ()
    coords, which = shapely.get_coordinates(shapely.get_exterior_ring(pieces), return_index=True)
    if opened.is_empty:
        depth = np.full(len(pieces), np.inf)
    else:
        dist = shapely.distance(opened, shapely.points(coords))
        depth = np.full(len(pieces), -np.inf)
        np.maximum.at(depth, which, dist)
    out = []
    for (x0, s0, x1, s1), deep in zip(shapely.bounds(pieces), depth >= SLIVER_MM / 2):
        if not deep:
            continue  # the rounding sliver of a sharp but cuttable corner
        side = "right" if right is not None and (x0 + x1) / 2 > 0 else "left"
        out.append((side, round(float(s0), 2), round(float(s1), 2)))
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
