"""The published sandbox's contact search, vectorised over displacements and tip samples.

For every displacement d at once: the arm's 12-level bisection on [0, 20] deg, testing 64 of
the 252 tip samples against the corner-rounded solid region; then the scan of the 252 samples
of the non-penetrating candidate for the first one within 0.005 mm of the rounded path. See
``shared/reference/sandbox-estimator.md`` and ``docs/estimator.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from station.model._path import CubicPath, round_corners
from station.model.geometry import TIP_SAMPLES, TIP_SUBSAMPLING, Arm, rotate

CONTACT_TOLERANCE_MM = 0.005
#: Halvings before the contact scan (sandbox: scan once the level count exceeds 10).
SCAN_AFTER_LEVEL = 10
#: Guard against endless refinement when no sample ever comes within tolerance.
MAX_LEVELS = 48

CONTACT, NO_CONTACT, EXCEED = 0, 1, 2


@dataclass(frozen=True)
class Contact:
    """Per-displacement contact results of one side (arrays of length D)."""

    status: np.ndarray  # int: CONTACT / NO_CONTACT / EXCEED
    angle_deg: np.ndarray
    point: np.ndarray  # (D, 2) contact point (u, s) on the undisplaced profile; NaN if none
    tangent: np.ndarray  # (D, 2) unit tangent of the profile at the contact, along s


def tested_indices(n: int = TIP_SAMPLES, sub: int = TIP_SUBSAMPLING) -> np.ndarray:
    """Indices of the tip samples tested during bisection: 0, 4, ..., and the last."""
    idx = np.arange(0, n, sub)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def _any_inside(path: CubicPath, tip: np.ndarray, pivot, theta_deg: np.ndarray, d_mm: np.ndarray) -> np.ndarray:
    pts = rotate(tip[None, :, :], pivot, np.deg2rad(theta_deg)[:, None])
    inside = path.contains(pts[..., 0], pts[..., 1] + d_mm[:, None])
    return inside.any(axis=1)


def sandbox_contact(arm: Arm, profile_points: np.ndarray, d_mm: np.ndarray) -> Contact:
    """The sandbox's contact for a (u, s) polyline at displacements ``d_mm``."""
    path = round_corners(profile_points)
    return contact_on_path(arm, path, np.asarray(d_mm, dtype=float))


def contact_on_path(arm: Arm, path: CubicPath, d_mm: np.ndarray) -> Contact:
    n_d = len(d_mm)
    samples = arm.tip_samples()
    tested = samples[tested_indices(len(samples))]
    pivot = arm.pivot
    amax = arm.max_angle_deg

    in_s = _any_inside(path, tested, pivot, np.zeros(n_d), d_mm)
    in_m = _any_inside(path, tested, pivot, np.full(n_d, amax / 2), d_mm)
    in_e = _any_inside(path, tested, pivot, np.full(n_d, amax), d_mm)
    first = in_s & ~in_m
    second = ~first & in_m & ~in_e
    # Neither half brackets the transition (e.g. outside at 0 but inside at 10 deg): the
    # sandbox recurses with undefined angles and ends in "no contact".
    status = np.select([in_s & in_m & in_e, first | second], [EXCEED, CONTACT], NO_CONTACT)
    lo = np.where(second, amax / 2, 0.0)
    hi = np.where(first, amax / 2, amax)
    active = status == CONTACT

    angle = np.zeros(n_d)
    point = np.full((n_d, 2), np.nan)
    tangent = np.full((n_d, 2), np.nan)
    level = 0
    while True:
        if level > SCAN_AFTER_LEVEL:
            idx = np.flatnonzero(active)
            if idx.size:
                found, p, t = _scan(path, samples, pivot, hi[idx], d_mm[idx])
                hit = idx[found]
                angle[hit] = lo[hit]
                point[hit] = p[found]
                tangent[hit] = t[found]
                active[hit] = False
        if not active.any():
            break
        level += 1
        if level >= MAX_LEVELS:
            # Never within tolerance (a pathological profile): report the bracket's penetrating end.
            idx = np.flatnonzero(active)
            angle[idx] = lo[idx]
            found, p, t = _scan(path, samples, pivot, hi[idx], d_mm[idx], tol=np.inf)
            point[idx], tangent[idx] = p, t
            break
        idx = np.flatnonzero(active)
        m = 0.5 * (lo[idx] + hi[idx])
        inside = _any_inside(path, tested, pivot, m, d_mm[idx])
        lo[idx] = np.where(inside, m, lo[idx])
        hi[idx] = np.where(inside, hi[idx], m)
    return Contact(status=status, angle_deg=np.where(status == CONTACT, angle, 0.0), point=point, tangent=tangent)


def _candidates(path: CubicPath, s: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(query index, segment index) pairs whose s ranges come within ``tol``, in segment order."""
    ns = path.node_s
    nseg = path.n_segments
    if np.isfinite(tol) and path.monotone:
        j0 = np.clip(np.searchsorted(ns, s - tol, side="left") - 1, 0, nseg - 1)
        j1 = np.clip(np.searchsorted(ns, s + tol, side="right") - 1, 0, nseg - 1)
        valid = (s >= ns[0] - tol) & (s <= ns[-1] + tol)
        cnt = np.where(valid, j1 - j0 + 1, 0)
        q = np.repeat(np.arange(len(s)), cnt)
        offs = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        return q, j0[q] + offs
    q = np.repeat(np.arange(len(s)), nseg)
    return q, np.tile(np.arange(nseg), len(s))


def _scan(path: CubicPath, samples: np.ndarray, pivot, theta_deg: np.ndarray, d_mm: np.ndarray, tol: float = CONTACT_TOLERANCE_MM):
    """For each displacement: the first tip sample within ``tol`` of the path (in sample order).

    Returns (found, point, tangent); point and tangent are those of that sample's nearest
    point on the path (Paper.js convention at a vertex: the following segment's tangent).
    """
    n_d, n_t = len(d_mm), len(samples)
    pts = rotate(samples[None, :, :], pivot, np.deg2rad(theta_deg)[:, None])
    pts[..., 1] += d_mm[:, None]
    flat = pts.reshape(-1, 2)
    q, k = _candidates(path, flat[:, 1], tol if np.isfinite(tol) else np.inf)
    found = np.zeros(n_d, dtype=bool)
    point = np.full((n_d, 2), np.nan)
    tangent = np.full((n_d, 2), np.nan)
    if q.size == 0:
        return found, point, tangent
    t, dist = path.nearest_on(k, flat[q])
    # Nearest segment per query: the first one with the smallest distance.
    order = np.lexsort((k, dist, q))
    q_s, k_s, t_s, dist_s = q[order], k[order], t[order], dist[order]
    first_of_q = np.r_[True, q_s[1:] != q_s[:-1]]
    qq, kk, tt, dd = q_s[first_of_q], k_s[first_of_q], t_s[first_of_q], dist_s[first_of_q]
    ok = dd < tol if np.isfinite(tol) else np.ones_like(dd, dtype=bool)
    qq, kk, tt = qq[ok], kk[ok], tt[ok]
    if qq.size == 0:
        return found, point, tangent
    disp = qq // n_t
    # The first qualifying sample per displacement (qq is sorted, so the first occurrence).
    first = np.r_[True, disp[1:] != disp[:-1]]
    disp, kk, tt = disp[first], kk[first], tt[first]
    p = path.point(kk, tt)
    tk, ttan = _paper_tangent_site(path, kk, tt)
    found[disp] = True
    point[disp] = p
    tangent[disp] = path.unit_tangent(tk, ttan)
    return found, point, tangent


def _paper_tangent_site(path: CubicPath, k: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where Paper.js evaluates the tangent of a nearest location (segment, time).

    A location at the very end of a segment is re-found by arc-length offset, which lands at
    the start of the next segment of non-zero length (the last segment keeps its end).
    """
    k = k.copy()
    t = t.copy()
    at_end = t >= 1.0
    if np.any(at_end):
        lengths = np.hypot(*(path.p1 - path.p0).T) + (~path.straight)  # curved: surely non-zero
        nonzero = np.flatnonzero(lengths > 0)
        nxt = np.searchsorted(nonzero, k[at_end] + 1)
        has = nxt < len(nonzero)
        ke = k[at_end]
        te = t[at_end]
        ke[has] = nonzero[nxt[has]]
        te[has] = 0.0
        k[at_end] = ke
        t[at_end] = te
    return k, t
