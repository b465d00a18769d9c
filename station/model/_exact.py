"""The exact-geometry contact: the true first contact of the rotating arm tip with the profile.

The tip is the continuous polyline tip_start -> apex -> tip_end; the profile is the
unrounded polyline (optionally eroded by the laser kerf), closed toward -u like the
sandbox's region. Coming down from 20 deg, the arm first touches the profile at the largest
angle at which a tip vertex lies on a profile segment, or a profile vertex on a tip segment;
both events are circle-segment intersections solved in closed form, vectorised over all
displacements and the segments within the tip's reach.
"""

from __future__ import annotations

import numpy as np

from station.model._path import EXTENSION_MM, CubicPath
from station.model._sandbox import CONTACT, EXCEED, NO_CONTACT, Contact
from station.model.geometry import Arm, rotate


def kerf_offset(points: np.ndarray, kerf_mm: float) -> np.ndarray:
    """The profile eroded by ``kerf_mm`` toward the slider interior (a function u(s) again)."""
    if kerf_mm <= 0:
        return points
    from shapely.geometry import Polygon

    length = points[-1, 1]
    pad = 5.0
    ext = np.vstack([[points[0, 0], -pad], points, [points[-1, 0], length + pad]])
    ring = np.vstack([ext, [[-20.0, length + pad], [-20.0, -pad]]])
    eroded = Polygon(ring).buffer(-kerf_mm, quad_segs=8)
    if eroded.is_empty or eroded.geom_type != "Polygon":
        from station.errors import ProfileError

        raise ProfileError(f"a kerf of {kerf_mm:g} mm erodes the profile away")
    xy = np.asarray(eroded.exterior.coords)[:-1]
    side = xy[:, 0] > -20.0 + kerf_mm + 1.0
    # Roll so the profile-side chain is contiguous, then order it by s.
    start = int(np.argmax(side & ~np.roll(side, 1)))
    xy = np.roll(xy, -start, axis=0)
    chain = xy[np.roll(side, -start)]
    chain = chain[np.argsort(chain[:, 1], kind="stable")]
    keep = np.r_[True, np.diff(chain[:, 1]) > 1e-9]
    chain = chain[keep]
    u = np.interp(np.clip(points[:, 1], chain[0, 1], chain[-1, 1]), chain[:, 1], chain[:, 0])
    inner = chain[(chain[:, 1] > 0) & (chain[:, 1] < length)]
    out = np.vstack([[u[0], 0.0], inner, [u[-1], length]])
    return out


def _circle_segment(center, radius2, a, b):
    """Parameters lam in [0, 1] (two roots, NaN if none) where |a + lam (b - a) - center|^2 = r^2."""
    e = b - a
    f = a - center
    qa = (e * e).sum(-1)
    qb = 2 * (f * e).sum(-1)
    qc = (f * f).sum(-1) - radius2
    disc = qb * qb - 4 * qa * qc
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(disc)
        l1 = (-qb - root) / (2 * qa)
        l2 = (-qb + root) / (2 * qa)
    ok1 = (disc >= 0) & (l1 >= 0) & (l1 <= 1)
    ok2 = (disc >= 0) & (l2 >= 0) & (l2 <= 1)
    return np.where(ok1, l1, np.nan), np.where(ok2, l2, np.nan)


def _angle_between(p, frm, to):
    """Signed angle (rad, CCW in (u, s)) rotating ``frm`` onto ``to`` about ``p``."""
    v = frm - p
    w = to - p
    return np.arctan2(v[..., 0] * w[..., 1] - v[..., 1] * w[..., 0], (v * w).sum(-1))


def exact_contact(arm: Arm, profile_points: np.ndarray, d_mm: np.ndarray, *, kerf_mm: float = 0.0) -> Contact:
    pts = kerf_offset(np.asarray(profile_points, dtype=float), kerf_mm)
    d_mm = np.asarray(d_mm, dtype=float)
    n_d = len(d_mm)
    pivot = np.asarray(arm.pivot)
    amax = np.deg2rad(arm.max_angle_deg)
    tip = arm.tip

    # Boundary of the region: the profile plus the caps running 100 mm toward -u.
    verts = np.vstack([pts[:1] - (EXTENSION_MM, 0.0), pts, pts[-1:] - (EXTENSION_MM, 0.0)])
    seg_a, seg_b = verts[:-1], verts[1:]

    # Only segments within the swept tip's reach (in s, relative to the arm) can be touched.
    swept = rotate(arm.tip_samples(64)[None], arm.pivot, np.linspace(0, amax, 9)[:, None])
    s_lo, s_hi = swept[..., 1].min() - 0.5, swept[..., 1].max() + 0.5
    seg_smin = np.minimum(seg_a[:, 1], seg_b[:, 1])
    seg_smax = np.maximum(seg_a[:, 1], seg_b[:, 1])
    # Segments are in s order except the caps; a window per displacement over the sorted list.
    j0 = np.searchsorted(np.maximum.accumulate(seg_smax), s_lo + d_mm, side="left")
    j1 = np.searchsorted(seg_smin, s_hi + d_mm, side="right")  # seg_smin is non-decreasing
    width = max(1, int((j1 - j0).max()) + 1)
    idx = j0[:, None] + np.arange(width)[None, :]
    valid = idx < np.minimum(j1, len(seg_a))[:, None]
    idx = np.clip(idx, 0, len(seg_a) - 1)
    shift = np.stack([np.zeros(n_d), d_mm], axis=1)[:, None, :]
    A = seg_a[idx] - shift  # (D, W, 2) in the arm frame
    B = seg_b[idx] - shift

    best = np.full(n_d, -np.inf)
    best_point = np.full((n_d, 2), np.nan)
    best_tan = np.full((n_d, 2), np.nan)

    # (a) a tip vertex on a profile segment.
    for v in tip:
        r2 = ((v - pivot) ** 2).sum()
        for lam in _circle_segment(pivot, r2, A, B):
            x = A + np.nan_to_num(lam)[..., None] * (B - A)
            th = _angle_between(pivot, v, x)
            th = np.where(valid & np.isfinite(lam) & (th >= -1e-12) & (th <= amax + 1e-12), th, -np.inf)
            k = np.argmax(th, axis=1)
            cand = th[np.arange(n_d), k]
            better = cand > best
            best = np.where(better, cand, best)
            seg_dir = (B - A)[np.arange(n_d), k]
            best_tan = np.where(better[:, None], seg_dir, best_tan)
            best_point = np.where(better[:, None], x[np.arange(n_d), k] + shift[:, 0, :], best_point)

    # (b) a profile vertex on a tip segment (the contact face is the tip's).
    Qs = np.concatenate([A, B[:, -1:, :]], axis=1)
    qvalid = np.concatenate([valid, valid[:, -1:]], axis=1)
    r2 = ((Qs - pivot) ** 2).sum(-1)
    for ta, tb in ((tip[0], tip[1]), (tip[1], tip[2])):
        for lam in _circle_segment(pivot, r2, ta, tb):
            y = ta + np.nan_to_num(lam)[..., None] * (tb - ta)
            th = _angle_between(pivot, y, Qs)
            th = np.where(qvalid & np.isfinite(lam) & (th >= -1e-12) & (th <= amax + 1e-12), th, -np.inf)
            k = np.argmax(th, axis=1)
            cand = th[np.arange(n_d), k]
            better = cand > best
            best = np.where(better, cand, best)
            safe = np.where(np.isfinite(cand), cand, 0.0)
            c, s = np.cos(safe), np.sin(safe)
            du, ds = tb - ta
            face = np.stack([du * c - ds * s, du * s + ds * c], axis=1)
            best_tan = np.where(better[:, None], face, best_tan)
            best_point = np.where(better[:, None], Qs[np.arange(n_d), k] + shift[:, 0, :], best_point)

    # The tip at amax must be clear of the region, else the spring's range is exceeded.
    poly = CubicPath.polyline(pts)
    end_tip = rotate(np.vstack([tip, arm.tip_samples(505)])[None], arm.pivot, np.full((n_d, 1), amax))
    exceed = poly.contains(end_tip[..., 0] + 1e-9, end_tip[..., 1] + d_mm[:, None]).any(axis=1)
    status = np.where(exceed, EXCEED, np.where(np.isfinite(best), CONTACT, NO_CONTACT))
    tan = best_tan / np.hypot(best_tan[:, 0], best_tan[:, 1])[:, None]
    tan = np.where((tan[:, 1] < 0)[:, None], -tan, tan)  # along +s, like the profile path
    angle = np.where(status == CONTACT, np.rad2deg(np.clip(best, 0.0, amax)), 0.0)
    ok = status == CONTACT
    return Contact(
        status=status,
        angle_deg=angle,
        point=np.where(ok[:, None], best_point, np.nan),
        tangent=np.where(ok[:, None], tan, np.nan),
    )
