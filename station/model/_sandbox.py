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
#: Up to this many displacements the pruned search keeps its bounds dense.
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
        return _search(arm, path, d_mm, _PrunedGaps(arm, path, d_mm, lip))
    return _search(arm, path, d_mm, None)


class _PrunedGaps:
    """Region tests that skip points provably outside, from earlier clearances (Lipschitz).

    ``path.gap`` changes by at most ``lip`` times a point's displacement, and rotating a tip
    sample at radius r by dtheta moves it at most r * dtheta. A tested sample whose last
    computed clearance exceeds that bound for every angle left in its bracket can never be
    inside again and is dropped; only the remaining ("alive") pairs are evaluated, so the
    answers are exactly those of the full test.
    """

    def __init__(self, arm: Arm, path: CubicPath, d_mm: np.ndarray, lip: float) -> None:
        self.path = path
        self.pivot = arm.pivot
        self.d = d_mm
        self.lip = lip * (1 + 1e-9)
        self.samples = arm.tip_samples()
        self.tested_idx = tested_indices(len(self.samples))
        self.tested = self.samples[self.tested_idx]
        # Clearance lost per degree of rotation, per tested sample (mm/deg).
        self.rate = self.lip * np.hypot(*(self.tested - np.asarray(arm.pivot)).T) * (np.pi / 180)
        n = len(d_mm)
        # The two latest clearances of every (displacement, tested sample) and their angles.
        self.g = np.full((n, len(self.tested)), -np.inf)  # unknown: must be evaluated
        self.th = np.zeros((n, len(self.tested)))
        self.g2 = np.full((n, len(self.tested)), -np.inf)
        self.th2 = np.zeros((n, len(self.tested)))
        self.alive: tuple[np.ndarray, np.ndarray] | None = None
        seg = np.hypot(*np.diff(arm.tip, axis=0).T).sum()
        self.spacing = seg / (len(self.samples) - 1)

    def _gap_pairs(self, di: np.ndarray, pts: np.ndarray, theta_deg: np.ndarray) -> np.ndarray:
        th = np.deg2rad(theta_deg)
        c, s = np.cos(th), np.sin(th)
        pu, ps = self.pivot
        du = pts[:, 0] - pu
        ds = pts[:, 1] - ps
        return self.path.gap(pu + du * c - ds * s, ps + du * s + ds * c + self.d[di])

    def _store(self, r: np.ndarray, c: np.ndarray, g: np.ndarray, theta: np.ndarray) -> None:
        self.g2[r, c] = self.g[r, c]
        self.th2[r, c] = self.th[r, c]
        self.g[r, c] = g
        self.th[r, c] = theta

    def any_inside_rows(self, rows_mask: np.ndarray, theta_deg: float) -> np.ndarray:
        """All tested samples of the displacements in ``rows_mask`` at one angle (no pruning)."""
        rows = np.flatnonzero(rows_mask)
        q = rotate(self.tested[None, :, :], self.pivot, np.deg2rad(theta_deg))
        g = self.path.gap(np.broadcast_to(q[..., 0], (len(rows), len(self.tested))), q[..., 1] + self.d[rows, None])
        r = np.repeat(rows, len(self.tested))
        c = np.tile(np.arange(len(self.tested)), len(rows))
        self._store(r, c, g.ravel(), np.full(r.shape, float(theta_deg)))
        out = np.zeros(len(self.d), dtype=bool)
        out[rows] = (g <= ON_PATH_MM).any(axis=1)
        return out

    def _lower_bound(self, rows, cols, theta) -> np.ndarray:
        """A lower bound of the clearance at ``theta`` from the two stored clearances."""
        rate = self.rate[cols]
        return np.maximum(
            self.g[rows, cols] - rate * np.abs(theta - self.th[rows, cols]),
            self.g2[rows, cols] - rate * np.abs(theta - self.th2[rows, cols]),
        )

    def any_inside(self, active: np.ndarray, mid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """For every displacement (only ``active`` ones matter) at angle ``mid``."""
        if len(self.d) <= DENSE_ROWS:
            # Few displacements: dense bounds cost fewer NumPy calls than pair lists.
            rows_a = np.flatnonzero(active)
            m = mid[rows_a][:, None]
            bound = np.maximum(
                self.g[rows_a] - self.rate * np.abs(m - self.th[rows_a]),
                self.g2[rows_a] - self.rate * np.abs(m - self.th2[rows_a]),
            )
            r_loc, c = np.nonzero(bound <= ON_PATH_MM)
            r = rows_a[r_loc]
            g = self._gap_pairs(r, self.tested[c], mid[r])
            self._store(r, c, g, mid[r])
            return np.bincount(r, weights=(g <= ON_PATH_MM), minlength=len(self.d)) > 0
        if self.alive is None:
            rows, cols = np.nonzero(np.broadcast_to(active[:, None], self.g.shape))
        else:
            rows, cols = self.alive
            keep = active[rows]
            rows, cols = rows[keep], cols[keep]
        # Drop pairs that cannot be inside anywhere in their bracket [lo, hi]: each stored
        # clearance bounds the whole bracket by its value at the farther end.
        rate = self.rate[cols]
        lo_r, hi_r = lo[rows], hi[rows]
        th1, th2 = self.th[rows, cols], self.th2[rows, cols]
        b1 = self.g[rows, cols] - rate * np.maximum(np.abs(lo_r - th1), np.abs(hi_r - th1))
        b2 = self.g2[rows, cols] - rate * np.maximum(np.abs(lo_r - th2), np.abs(hi_r - th2))
        never = np.maximum(b1, b2) > ON_PATH_MM
        rows, cols = rows[~never], cols[~never]
        self.alive = (rows, cols)
        need = self._lower_bound(rows, cols, mid[rows]) <= ON_PATH_MM
        r, c = rows[need], cols[need]
        g = self._gap_pairs(r, self.tested[c], mid[r])
        self._store(r, c, g, mid[r])
        return np.bincount(r, weights=(g <= ON_PATH_MM), minlength=len(self.d)) > 0

    def scan_candidates(self, idx: np.ndarray, theta_deg: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """(row in ``idx``, sample index) pairs that may lie within ``tol`` of the path."""
        n_t = len(self.samples)
        k = len(idx)
        # Lower bounds of |gap| at the scan angle for the tested samples: exact for the alive
        # pairs, from the stored clearance (which is then positive) for the dropped ones.
        rr = np.repeat(idx, len(self.tested))
        cc = np.tile(np.arange(len(self.tested)), k)
        lb_t = self._lower_bound(rr, cc, np.repeat(theta_deg, len(self.tested))).reshape(k, -1)
        alive = np.zeros(self.g.shape, dtype=bool)
        if self.alive is not None:
            alive[self.alive] = True
        alive = alive[idx] | ~np.isfinite(lb_t)
        r, c = np.nonzero(alive)
        exact = np.full((k, len(self.tested)), np.nan)
        exact[r, c] = self._gap_pairs(idx[r], self.tested[c], theta_deg[r])
        absg = np.where(alive, np.abs(exact), np.maximum(lb_t, 0.0))
        i = np.arange(n_t)
        right = np.clip(np.searchsorted(self.tested_idx, i, side="left"), 0, len(self.tested_idx) - 1)
        left = np.clip(np.searchsorted(self.tested_idx, i, side="right") - 1, 0, len(self.tested_idx) - 1)
        step = self.lip * self.spacing
        lb = np.maximum(
            absg[:, left] - step * np.abs(i - self.tested_idx[left]),
            absg[:, right] - step * np.abs(self.tested_idx[right] - i),
        )
        reach = self.lip * tol * (1 + 1e-9) + 1e-12
        rows, cols = np.nonzero(lb <= reach)
        g = np.full(len(rows), np.nan)
        is_tested = np.isin(cols, self.tested_idx)
        pos = np.searchsorted(self.tested_idx, cols[is_tested])
        g[is_tested] = exact[rows[is_tested], pos]
        todo = ~np.isfinite(g)
        g[todo] = self._gap_pairs(idx[rows[todo]], self.samples[cols[todo]], theta_deg[rows[todo]])
        keep = np.abs(g) <= reach
        return rows[keep], cols[keep]


def _search(arm: Arm, path: CubicPath, d_mm: np.ndarray, pruned: "_PrunedGaps | None") -> Contact:
    n_d = len(d_mm)
    samples = arm.tip_samples()
    tested = samples[tested_indices(len(samples))]
    pivot = arm.pivot
    amax = arm.max_angle_deg

    if pruned is not None:
        # Only the tests that decide the branch: E matters only where M is inside, S where M
        # is outside or E inside (the other values cannot change the outcome).
        every = np.ones(n_d, dtype=bool)
        in_m = pruned.any_inside_rows(every, amax / 2)
        in_e = pruned.any_inside_rows(in_m, amax)
        in_s = pruned.any_inside_rows(~in_m | in_e, 0.0)
    else:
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
                if pruned is not None:
                    rows, cols = pruned.scan_candidates(idx, hi[idx], CONTACT_TOLERANCE_MM)
                else:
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
        if pruned is not None:
            mid = 0.5 * (lo + hi)
            inside = pruned.any_inside(active, mid, lo, hi)[idx]
            m = mid[idx]
        else:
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
