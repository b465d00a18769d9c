"""The exact-geometry contact: the true first contact of the rotating arm tip with the profile.

The tip is the continuous polyline tip_start -> apex -> tip_end. The profile is the cut
edge: the polyline with its corners filleted like the sandbox's (R = 0.3 mm;
:func:`~station.model._path.fillet_corners`, without the sandbox's index-shift quirk), or
sharp with ``corner_radius_mm=0``, then eroded by the laser kerf; it is closed toward -u like
the sandbox's region. Fillets are replaced by chords within 0.1 um of the cubic. Coming down
from 20 deg, the arm first touches the profile at the largest angle at which a tip vertex lies
on a profile chord, or a profile vertex on a tip segment; both events are circle-segment
intersections solved in closed form, vectorised over all displacements and the chords within
the tip's reach. A tip vertex touching a fillet takes the cubic's own tangent there.
"""

from __future__ import annotations

import numpy as np

from station.model._path import EXTENSION_MM, ROUND_R_MM, CubicPath, fillet_corners, flatten_monotone
from station.model._sandbox import CONTACT, EXCEED, NO_CONTACT, Contact
from station.model.geometry import Arm, rotate


#: Chords of a filleted edge before the kerf erodes it (each turns by at most about 1 deg).
KERF_CHORD_TOL_MM = 1e-5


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


def _circle_hits(cu, cs, r2, au, as_, bu, bs):
    """Roots lam in [0, 1] of |a + lam (b - a) - c|^2 = r^2 (broadcast arrays, per component).

    Returns (index tuple of the hits in the broadcast shape, lam at the hits), both roots.
    """
    eu, es = bu - au, bs - as_
    fu, fs = au - cu, as_ - cs
    qa = eu * eu + es * es
    qb = 2 * (fu * eu + fs * es)
    qc = fu * fu + fs * fs - r2
    disc = qb * qb - 4 * qa * qc
    shape = np.broadcast(qa, qb, qc).shape
    hits, lams = [], []
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        for sign in (-1.0, 1.0):
            lam = np.broadcast_to((-qb + sign * root) / (2 * qa), shape)
            ok = (lam >= 0) & (lam <= 1)
            idx = np.nonzero(ok)
            hits.append(idx)
            lams.append(lam[idx])
    index = tuple(np.concatenate([h[k] for h in hits]) for k in range(len(shape)))
    return index, np.concatenate(lams)


def _angle(pu, ps, fu, fs, tu, ts):
    """Signed angle (rad, CCW in (u, s)) rotating point f onto point t about p."""
    vu, vs = fu - pu, fs - ps
    wu, ws = tu - pu, ts - ps
    return np.arctan2(vu * ws - vs * wu, vu * wu + vs * ws)


def exact_contact(
    arm: Arm,
    profile_points: np.ndarray,
    d_mm: np.ndarray,
    *,
    kerf_mm: float = 0.0,
    corner_radius_mm: float = ROUND_R_MM,
) -> Contact:
    """The true first contact for a (u, s) polyline at displacements ``d_mm`` (mm).

    ``corner_radius_mm`` fillets the polyline's corners (0: sharp corners, the bare
    polyline); ``kerf_mm`` then erodes that edge toward -u.
    """
    path = fillet_corners(np.asarray(profile_points, dtype=float), corner_radius_mm)
    if kerf_mm > 0:
        # The designed (filleted) edge, moved inward by the kerf: the offset of a fillet is no
        # cubic, so the eroded edge is a polyline of fine chords (their own tangents).
        fine = flatten_monotone(path, KERF_CHORD_TOL_MM)[0] if not path.straight.all() else path.flatten()
        path = CubicPath.polyline(kerf_offset(fine, kerf_mm))
    pts, chord_k, chord_t0, chord_t1 = flatten_monotone(path)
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
    tip = [tuple(p) for p in tip]

    Au, As, Bu, Bs = A[..., 0], A[..., 1], B[..., 0], B[..., 1]
    pu, ps = pivot
    lo_ok, hi_ok = -1e-12, amax + 1e-12
    rows_l, ang_l, pt_l, tan_l = [], [], [], []

    # (a) a tip vertex on a profile segment (the touched face is the profile's).
    for vu, vs in tip:
        (r, w), lam = _circle_hits(pu, ps, (vu - pu) ** 2 + (vs - ps) ** 2, Au, As, Bu, Bs)
        keep = valid[r, w]
        r, w, lam = r[keep], w[keep], lam[keep]
        xu = Au[r, w] + lam * (Bu[r, w] - Au[r, w])
        xs = As[r, w] + lam * (Bs[r, w] - As[r, w])
        th = _angle(pu, ps, vu, vs, xu, xs)
        ok = (th >= lo_ok) & (th <= hi_ok)
        r, w, th, xu, xs, lam = r[ok], w[ok], th[ok], xu[ok], xs[ok], lam[ok]
        tu, ts = Bu[r, w] - Au[r, w], Bs[r, w] - As[r, w]
        # On a fillet's chord, the cubic's tangent at the matching parameter (chord j of
        # the profile is boundary segment j + 1; the caps are the first and last).
        chord = idx[r, w] - 1
        on_curve = (chord >= 0) & (chord < len(chord_k))
        on_curve[on_curve] = ~path.straight[chord_k[chord[on_curve]]]
        if on_curve.any():
            c = chord[on_curve]
            t = chord_t0[c] + lam[on_curve] * (chord_t1[c] - chord_t0[c])
            tangent = path.derivative(chord_k[c], t)
            tu, ts = tu.copy(), ts.copy()
            tu[on_curve], ts[on_curve] = tangent[:, 0], tangent[:, 1]
        rows_l.append(r)
        ang_l.append(th)
        pt_l.append(np.column_stack([xu, xs + d_mm[r]]))
        tan_l.append(np.column_stack([tu, ts]))

    # (b) a profile vertex on a tip segment (the touched face is the tip's).
    Qu = np.concatenate([Au, Bu[:, -1:]], axis=1)
    Qs = np.concatenate([As, Bs[:, -1:]], axis=1)
    qvalid = np.concatenate([valid, valid[:, -1:]], axis=1)
    r2q = (Qu - pu) ** 2 + (Qs - ps) ** 2
    for (au, as_), (bu, bs) in ((tip[0], tip[1]), (tip[1], tip[2])):
        (r, w), lam = _circle_hits(pu, ps, r2q, au, as_, bu, bs)
        keep = qvalid[r, w]
        r, w, lam = r[keep], w[keep], lam[keep]
        yu = au + lam * (bu - au)
        ys = as_ + lam * (bs - as_)
        th = _angle(pu, ps, yu, ys, Qu[r, w], Qs[r, w])
        ok = (th >= lo_ok) & (th <= hi_ok)
        r, w, th = r[ok], w[ok], th[ok]
        c, s = np.cos(th), np.sin(th)
        du, ds = bu - au, bs - as_
        rows_l.append(r)
        ang_l.append(th)
        pt_l.append(np.column_stack([Qu[r, w], Qs[r, w] + d_mm[r]]))
        tan_l.append(np.column_stack([du * c - ds * s, du * s + ds * c]))

    rows = np.concatenate(rows_l)
    ang = np.concatenate(ang_l)
    pts_c = np.concatenate(pt_l)
    tans = np.concatenate(tan_l)
    best = np.full(n_d, -np.inf)
    best_point = np.full((n_d, 2), np.nan)
    best_tan = np.full((n_d, 2), np.nan)
    if rows.size:
        # The largest touching angle per displacement (stable: the first event on ties).
        order = np.lexsort((-np.arange(len(rows)), ang, rows))
        last = np.r_[rows[order][1:] != rows[order][:-1], True]
        pick = order[last]
        best[rows[pick]] = ang[pick]
        best_point[rows[pick]] = pts_c[pick]
        best_tan[rows[pick]] = tans[pick]

    # The tip at amax must be clear of the region, else the spring's range is exceeded.
    poly = CubicPath.polyline(pts)
    end_tip = rotate(np.vstack([tip, arm.tip_samples(127)])[None], arm.pivot, np.full((n_d, 1), amax))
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
