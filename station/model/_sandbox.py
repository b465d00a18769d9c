"""The published sandbox's contact search, vectorised over displacements and tip samples.

For every displacement d at once: the arm's 12-level bisection on [0, 20] deg, testing 64 of
the 252 tip samples against the corner-rounded solid region; then the scan of the 252 samples
of the non-penetrating candidate for the first one within 0.005 mm of the rounded path. See
``shared/reference/sandbox-estimator.md`` and ``docs/estimator.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from station.model._path import ON_PATH_MM, CubicPath, round_corners
from station.model.geometry import TIP_SAMPLES, TIP_SUBSAMPLING, Arm, rotate

CONTACT_TOLERANCE_MM = 0.005
#: Halvings before the contact scan (sandbox: scan once the level count exceeds 10).
SCAN_AFTER_LEVEL = 10
#: Guard against endless refinement when no sample ever comes within tolerance.
MAX_LEVELS = 48

CONTACT, NO_CONTACT, EXCEED = 0, 1, 2
#: Up to this many displacements the search evaluates bigger blocks in fewer NumPy calls.
DENSE_ROWS = 256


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
    """The sandbox's contact search on a (rounded) path, for all displacements at once."""
    lip = 1.0 + path.slope_bound
    if path.monotone and lip < 50.0:
        return _search_bracketed(arm, path, d_mm, lip)
    return _search(arm, path, d_mm, None)


def _search_bracketed(arm: Arm, path: CubicPath, d_mm: np.ndarray, lip: float) -> Contact:
    """The sandbox's search on a monotone path, every displacement at once, level by level.

    The same tests at the same angles as :func:`_search` (so the same answers), but each
    displacement keeps only the tested samples that can still be inside somewhere in its
    bracket: a sample's clearance ``path.gap`` changes by at most ``rate`` per degree, so with
    its clearances a and b at the bracket's ends it stays above (a + b - rate * width) / 2.
    Every level evaluates a (displacements x candidates) block; the blocks shrink fast.
    """
    n_d = len(d_mm)
    samples = arm.tip_samples()
    t_idx = tested_indices(len(samples))
    tested = samples[t_idx]
    pu, ps = arm.pivot
    amax = arm.max_angle_deg
    lip = lip * (1 + 1e-9)
    n_t = len(tested)
    # Column n_t is a sentinel far outside the region (a dropped candidate's place).
    du_t = np.append(tested[:, 0] - pu, 1e6)
    ds_t = np.append(tested[:, 1] - ps, 0.0)
    rate_t = np.append(lip * np.hypot(tested[:, 0] - pu, tested[:, 1] - ps) * (np.pi / 180), 0.0)

    def gaps(theta_deg: np.ndarray, d: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """Clearances of candidate samples ``cand`` (R, K) at angles (R, M): (R, M, K)."""
        th = np.deg2rad(theta_deg)[:, :, None]
        c, s = np.cos(th), np.sin(th)
        du = du_t[cand][:, None, :]
        ds = ds_t[cand][:, None, :]
        return path.gap(pu + du * c - ds * s, ps + du * s + ds * c + d[:, None, None])

    every = np.broadcast_to(np.arange(n_t), (n_d, n_t))
    g0 = gaps(np.broadcast_to([0.0, amax / 2, amax], (n_d, 3)), d_mm, every)
    in_s, in_m, in_e = (g0 <= ON_PATH_MM).any(axis=2).T
    first = in_s & ~in_m
    second = ~first & in_m & ~in_e
    status = np.select([in_s & in_m & in_e, first | second], [EXCEED, CONTACT], NO_CONTACT)
    angle = np.zeros(n_d)
    point = np.full((n_d, 2), np.nan)
    tangent = np.full((n_d, 2), np.nan)

    rows = np.flatnonzero(status == CONTACT)  # the displacements still searching
    lo = np.where(second[rows], amax / 2, 0.0)
    hi = np.where(first[rows], amax / 2, amax)
    d = d_mm[rows]
    g_lo = np.where(second[rows, None], g0[rows, 1], g0[rows, 0])
    g_hi = np.where(first[rows, None], g0[rows, 1], g0[rows, 2])
    cand = np.array(every[: len(rows)])
    # Levels per block: few displacements pay per NumPy call, many per evaluated sample.
    schedule = [2, 3, 3, 3] if n_d <= DENSE_ROWS else [1] * (SCAN_AFTER_LEVEL + 1)
    level = 0
    while rows.size:
        if level > SCAN_AFTER_LEVEL:
            found, p, t = _scan_at(path, samples, t_idx, lip, (pu, ps), hi, d)
            hit = rows[found]
            angle[hit] = lo[found]
            point[hit] = p[found]
            tangent[hit] = t[found]
            keep = ~found
            rows, lo, hi, d = rows[keep], lo[keep], hi[keep], d[keep]
            cand, g_lo, g_hi = cand[keep], g_lo[keep], g_hi[keep]
            if not rows.size:
                break
        if level + 1 >= MAX_LEVELS:
            # Never within tolerance (a pathological profile): the bracket's penetrating end
            # and the nearest of all samples.
            angle[rows] = lo
            r = np.repeat(np.arange(len(rows)), len(samples))
            c = np.tile(np.arange(len(samples)), len(rows))
            _, p, t = _scan(path, samples, (pu, ps), hi, d, r, c, tol=np.inf)
            point[rows], tangent[rows] = p, t
            break
        k = schedule.pop(0) if schedule else 1
        level += k
        # Drop the candidates that cannot be inside anywhere in the bracket; shrink the block.
        dead = 0.5 * (g_lo + g_hi - rate_t[cand] * (hi - lo)[:, None]) > ON_PATH_MM
        width = int(cand.shape[1] - dead.sum(axis=1).min())
        if width < cand.shape[1]:
            order = np.argsort(dead, axis=1, kind="stable")[:, : max(width, 1)]
            ar = np.arange(len(rows))[:, None]
            cand, g_lo, g_hi, dead = cand[ar, order], g_lo[ar, order], g_hi[ar, order], dead[ar, order]
        if dead.any():
            cand = np.where(dead, n_t, cand)
            g_lo = np.where(dead, np.inf, g_lo)
            g_hi = np.where(dead, np.inf, g_hi)
        # All the block's bisection angles at once: the grid lo + (hi - lo) m / 2^k (exact
        # dyadic numbers, equal to the halvings), then the halvings walked on the grid.
        n = 1 << k
        frac = np.arange(1, n) / n
        grid = lo[:, None] + (hi - lo)[:, None] * frac
        g = gaps(grid, d, cand)  # (R, n - 1, K)
        inside = (g <= ON_PATH_MM).any(axis=2)
        a = np.zeros(len(rows), dtype=np.intp)
        b = np.full(len(rows), n, dtype=np.intp)
        ar = np.arange(len(rows))
        for _ in range(k):
            c = (a + b) >> 1
            f = inside[ar, c - 1]
            a = np.where(f, c, a)
            b = np.where(f, b, c)
        ga = g[ar, np.maximum(a - 1, 0)]
        gb = g[ar, np.minimum(b - 1, n - 2)]
        g_lo = np.where((a > 0)[:, None], ga, g_lo)
        g_hi = np.where((b < n)[:, None], gb, g_hi)
        new_lo = np.where(a > 0, grid[ar, np.maximum(a - 1, 0)], lo)
        hi = np.where(b < n, grid[ar, np.minimum(b - 1, n - 2)], hi)
        lo = new_lo
    return Contact(status=status, angle_deg=np.where(status == CONTACT, angle, 0.0), point=point, tangent=tangent)


def _scan_at(path: CubicPath, samples: np.ndarray, t_idx: np.ndarray, lip: float, pivot, theta_deg: np.ndarray, d: np.ndarray):
    """The sandbox's contact scan of all tip samples at ``theta_deg`` (one angle per row).

    Only the samples that can lie within the tolerance of the path are scanned: ``path.gap``
    is within ``lip`` times the distance to the path, and neighbouring samples are
    ``spacing`` apart, so bounds from the tested samples' clearances rule out the rest.
    """
    pu, ps = pivot
    th = np.deg2rad(theta_deg)[:, None]
    c, s = np.cos(th), np.sin(th)
    if len(d) <= DENSE_ROWS:
        # Few displacements: all samples in one evaluation cost fewer NumPy calls than bounds.
        du = samples[:, 0] - pu
        ds = samples[:, 1] - ps
        g = path.gap(pu + du * c - ds * s, ps + du * s + ds * c + d[:, None])
        reach = lip * CONTACT_TOLERANCE_MM * (1 + 1e-9) + 1e-12
        rows, cols = np.nonzero(np.abs(g) <= reach)
        return _scan(path, samples, pivot, theta_deg, d, rows, cols)
    tested = samples[t_idx]
    du = tested[:, 0] - pu
    ds = tested[:, 1] - ps
    exact = path.gap(pu + du * c - ds * s, ps + du * s + ds * c + d[:, None])
    absg = np.abs(exact)
    n_s = len(samples)
    i = np.arange(n_s)
    right = np.clip(np.searchsorted(t_idx, i, side="left"), 0, len(t_idx) - 1)
    left = np.clip(np.searchsorted(t_idx, i, side="right") - 1, 0, len(t_idx) - 1)
    step = lip * float(np.hypot(*np.diff(samples, axis=0).T).max()) * (1 + 1e-9)
    lb = np.maximum(
        absg[:, left] - step * np.abs(i - t_idx[left]),
        absg[:, right] - step * np.abs(t_idx[right] - i),
    )
    reach = lip * CONTACT_TOLERANCE_MM * (1 + 1e-9) + 1e-12
    rows, cols = np.nonzero(lb <= reach)
    g = np.full(len(rows), np.nan)
    pos = np.searchsorted(t_idx, cols)
    is_tested = (pos < len(t_idx)) & (t_idx[np.minimum(pos, len(t_idx) - 1)] == cols)
    g[is_tested] = exact[rows[is_tested], pos[is_tested]]
    todo = ~is_tested
    if todo.any():
        pts = samples[cols[todo]]
        r = rows[todo]
        cu, su = c[r, 0], s[r, 0]
        pdu = pts[:, 0] - pu
        pds = pts[:, 1] - ps
        g[todo] = path.gap(pu + pdu * cu - pds * su, ps + pdu * su + pds * cu + d[r])
    keep = np.abs(g) <= reach
    return _scan(path, samples, pivot, theta_deg, d, rows[keep], cols[keep])


def _search(arm: Arm, path: CubicPath, d_mm: np.ndarray, pruned: None = None) -> Contact:
    """The sandbox's search, every test on all 64 tested samples (any path; the reference of
    :func:`_search_bracketed`, which the tests compare it with)."""
    n_d = len(d_mm)
    samples = arm.tip_samples()
    tested = samples[tested_indices(len(samples))]
    pivot = arm.pivot
    amax = arm.max_angle_deg

    in_s = _any_inside(path, tested, pivot, np.zeros(n_d), d_mm)
    in_e = _any_inside(path, tested, pivot, np.full(n_d, amax), d_mm)
    in_m = _any_inside(path, tested, pivot, np.full(n_d, amax / 2), d_mm)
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
                rows = np.repeat(np.arange(len(idx)), len(samples))
                cols = np.tile(np.arange(len(samples)), len(idx))
                found, p, t = _scan(path, samples, pivot, hi[idx], d_mm[idx], rows, cols)
                hit = idx[found]
                angle[hit] = lo[hit]
                point[hit] = p[found]
                tangent[hit] = t[found]
                active[hit] = False
        if not active.any():
            break
        level += 1
        idx = np.flatnonzero(active)
        if level >= MAX_LEVELS:
            # Never within tolerance (a pathological profile): the bracket's penetrating end
            # and the nearest of all samples.
            angle[idx] = lo[idx]
            rows = np.repeat(np.arange(len(idx)), len(samples))
            cols = np.tile(np.arange(len(samples)), len(idx))
            found, p, t = _scan(path, samples, pivot, hi[idx], d_mm[idx], rows, cols, tol=np.inf)
            point[idx], tangent[idx] = p, t
            break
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
    if not np.isfinite(tol):
        q = np.repeat(np.arange(len(s)), nseg)
        return q, np.tile(np.arange(nseg), len(s))
    cand = path.segment_index(tol).query(s)
    q, slot = np.nonzero(cand >= 0)
    return q, cand[q, slot]


def _scan(path: CubicPath, samples: np.ndarray, pivot, theta_deg: np.ndarray, d_mm: np.ndarray,
          rows: np.ndarray, cols: np.ndarray, tol: float = CONTACT_TOLERANCE_MM):
    """For each displacement row: the first tip sample (of the candidate pairs ``rows``,
    ``cols``, sorted by row then sample) within ``tol`` of the path.

    Returns (found, point, tangent); point and tangent are those of that sample's nearest
    point on the path (Paper.js convention at a vertex: the following segment's tangent).
    """
    n_d = len(d_mm)
    found = np.zeros(n_d, dtype=bool)
    point = np.full((n_d, 2), np.nan)
    tangent = np.full((n_d, 2), np.nan)
    if rows.size == 0:
        return found, point, tangent
    order = np.lexsort((cols, rows))
    rows, cols = rows[order], cols[order]
    flat = rotate(samples[cols], pivot, np.deg2rad(theta_deg[rows]))
    flat[:, 1] += d_mm[rows]
    q, k = _candidates(path, flat[:, 1], tol)
    if np.isfinite(tol) and q.size:
        # A segment lies in the bounding box of its control points: skip boxes out of reach.
        umin, umax = path.u_bounds()
        qu = flat[q, 0]
        near = (qu >= umin[k] - tol) & (qu <= umax[k] + tol)
        q, k = q[near], k[near]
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
    disp = rows[qq]
    # The first qualifying sample per displacement (qq is sorted, so the first occurrence).
    first = np.r_[True, disp[1:] != disp[:-1]]
    disp, kk, tt = disp[first], kk[first], tt[first]
    tk, ttan = _paper_tangent_site(path, kk, tt)
    found[disp] = True
    point[disp] = path.point(kk, tt)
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
