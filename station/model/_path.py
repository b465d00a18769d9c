"""Piecewise cubic paths in the (u, s) frame: the sandbox's corner rounding, point-in-region
tests and nearest points, vectorised over query points.

A :class:`CubicPath` is a chain of segments; a segment with zero handles is a straight line
(as in Paper.js). The solid region of a profile is everything at or below the path in u
(toward the slider interior) between its first and last s. Where the path is a function u(s)
(s non-decreasing along every segment's control polygon), the region test is an
interpolation; otherwise a signed crossing count on a flattened polygon is used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The sandbox's fillet: points at +-R of arc length from the vertex, handles of length H.
ROUND_R_MM = 1.5 / 5
ROUND_HANDLE_MM = 0.7 / 5
#: Points this close to the boundary count as inside (Paper.js "onPath"), mm.
ON_PATH_MM = 1e-11
#: The region extends this far toward -u from both ends (sandbox: 100 mm).
EXTENSION_MM = 100.0


@dataclass(frozen=True, eq=False)
class CubicPath:
    """Segments k = 0..E-1 from ``p0[k]`` to ``p1[k]`` with control points ``c1``, ``c2``."""

    p0: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    p1: np.ndarray
    straight: np.ndarray
    #: True when s never decreases along any segment (the region is {u <= u(s)}).
    monotone: bool
    #: s of the segment start points and of the last end point, (E+1,).
    node_s: np.ndarray

    @property
    def n_segments(self) -> int:
        return len(self.p0)

    @staticmethod
    def from_nodes(point: np.ndarray, handle_in: np.ndarray, handle_out: np.ndarray) -> "CubicPath":
        """Build from Paper.js-style segments: points with handles relative to them."""
        p0 = point[:-1]
        p1 = point[1:]
        c1 = p0 + handle_out[:-1]
        c2 = p1 + handle_in[1:]
        straight = ~(np.any(handle_out[:-1] != 0, axis=1) | np.any(handle_in[1:] != 0, axis=1))
        s_ctrl = np.stack([p0[:, 1], c1[:, 1], c2[:, 1], p1[:, 1]], axis=1)
        monotone = bool(np.all(np.diff(s_ctrl, axis=1) >= 0) and p1[-1, 1] > p0[0, 1])
        node_s = np.append(p0[:, 1], p1[-1, 1])
        return CubicPath(p0, c1, c2, p1, straight, monotone, node_s)

    @staticmethod
    def polyline(points: np.ndarray) -> "CubicPath":
        z = np.zeros_like(points)
        return CubicPath.from_nodes(points, z, z)

    # --- evaluation -------------------------------------------------------------------
    def point(self, k: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Points at parameter t of segments k (lines are parametrised linearly, like Paper.js)."""
        t = t[..., None]
        mt = 1.0 - t
        a, d = self.p0[k], self.p1[k]
        cubic = mt**3 * a + 3 * mt**2 * t * self.c1[k] + 3 * mt * t**2 * self.c2[k] + t**3 * d
        return np.where(self.straight[k][..., None], a + t * (d - a), cubic)

    def derivative(self, k: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = t[..., None]
        mt = 1.0 - t
        a, b, c, d = self.p0[k], self.c1[k], self.c2[k], self.p1[k]
        cubic = 3 * mt**2 * (b - a) + 6 * mt * t * (c - b) + 3 * t**2 * (d - c)
        return np.where(self.straight[k][..., None], d - a, cubic)

    def unit_tangent(self, k: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Unit tangent along the path direction; falls back to the chord where degenerate."""
        d = self.derivative(k, t)
        n = np.hypot(d[..., 0], d[..., 1])
        chord = self.p1[k] - self.p0[k]
        bad = n < 1e-12
        if np.any(bad):
            d = np.where(bad[..., None], chord, d)
            n = np.hypot(d[..., 0], d[..., 1])
        return d / np.where(n > 0, n, 1.0)[..., None]

    def segment_lengths(self) -> np.ndarray:
        t = np.linspace(0.0, 1.0, 33)
        k = np.repeat(np.arange(self.n_segments), len(t))
        pts = self.point(k, np.tile(t, self.n_segments)).reshape(self.n_segments, len(t), 2)
        return np.hypot(*np.diff(pts, axis=1).transpose(2, 0, 1)).sum(axis=1)

    def flatten(self, per_curve: int = 24) -> np.ndarray:
        """Points along the path (lines kept exact, cubics sampled), (M, 2)."""
        out = [self.p0[:1]]
        t = np.linspace(0.0, 1.0, per_curve + 1)[1:]
        for k in range(self.n_segments):  # once per profile, not in the estimator's loop
            if self.straight[k]:
                out.append(self.p1[k : k + 1])
            else:
                out.append(self.point(np.full(len(t), k), t))
        return np.concatenate(out)

    @property
    def slope_bound(self) -> float:
        """An upper bound of |du/ds| along the path (monotone paths; inf if vertical)."""
        cached = getattr(self, "_slope_cache", None)
        if cached is None:
            ctrl = np.stack([self.p0, self.c1, self.c2, self.p1], axis=1)
            ctrl = np.where(self.straight[:, None, None], np.stack([self.p0, self.p0, self.p1, self.p1], axis=1), ctrl)
            du = np.abs(np.diff(ctrl[..., 0], axis=1))
            ds = np.diff(ctrl[..., 1], axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                slope = np.where(du == 0, 0.0, du / ds)
            cached = float(np.max(slope)) if slope.size else 0.0
            if not np.isfinite(cached) or np.any((ds <= 0) & (du > 0)):
                cached = np.inf
            object.__setattr__(self, "_slope_cache", cached)
        return cached

    def gap(self, u: np.ndarray, s: np.ndarray) -> np.ndarray:
        """A signed clearance of points from the region (monotone paths): <= 0 exactly inside.

        ``max(u - u_path(clamp(s)), s - s_last, s_first - s)``, which is Lipschitz with
        constant ``1 + slope_bound`` in the point's position; the estimator uses that to skip
        points that cannot have crossed the boundary.
        """
        s = np.asarray(s, dtype=float)
        lo, hi = self.node_s[0], self.node_s[-1]
        up = self._u_inside(np.minimum(np.maximum(s, lo), hi))
        return np.maximum(np.asarray(u) - up, np.maximum(s - hi, lo - s))

    def _linear(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        cached = getattr(self, "_lin_cache", None)
        if cached is None:
            ds = self.p1[:, 1] - self.p0[:, 1]
            slope = np.where(ds > 0, (self.p1[:, 0] - self.p0[:, 0]) / np.where(ds > 0, ds, 1.0), 0.0)
            cached = (self.p0[:, 1].copy(), self.p0[:, 0].copy(), slope, bool(np.any(~self.straight)))
            object.__setattr__(self, "_lin_cache", cached)
        return cached

    def _interp_nodes(self) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
        """(node u, u at s_last by the last segment's formula, curved s edges, curved k), cached."""
        cached = getattr(self, "_interp_cache", None)
        if cached is None:
            s0, u0, slope, _ = self._linear()
            node_u = np.append(self.p0[:, 0], self.p1[-1, 0])
            last = self.n_segments - 1
            u_end = float(u0[last] + (self.node_s[-1] - s0[last]) * slope[last])
            curved = np.flatnonzero(~self.straight)
            edges = np.empty(2 * len(curved))
            edges[0::2] = self.node_s[curved]
            edges[1::2] = self.node_s[curved + 1]
            if len(curved) and curved[-1] == last:
                edges[-1] = np.inf  # s_last itself belongs to the last segment
            cached = (node_u, u_end, edges, curved)
            object.__setattr__(self, "_interp_cache", cached)
        return cached

    def _u_inside(self, s: np.ndarray) -> np.ndarray:
        """u of the path at ``s`` within [s_first, s_last] (monotone paths).

        Segment k holds node_s[k] <= s < node_s[k + 1] (the last one also s_last). Straight
        segments interpolate linearly (``np.interp`` computes the same expression as
        u0 + (s - s0) * slope, in C); cubic ones solve s(t) = s.
        """
        node_u, u_end, edges, curved = self._interp_nodes()
        u = np.interp(s, self.node_s, node_u)
        at_end = s >= self.node_s[-1]
        if np.any(at_end):
            u = np.where(at_end, u_end, u)
        if len(curved):
            j = np.searchsorted(edges, s, side="right")
            on = (j & 1).astype(bool)
            if np.any(on):
                kc = curved[(j[on] - 1) >> 1]
                sc = s[on]
                u[on] = self._u_cubic(kc, _solve_monotone_s(self, kc, sc))
        return u

    def _u_inside_reference(self, s: np.ndarray) -> np.ndarray:
        """The plain formula of :meth:`_u_inside` (kept for the tests of its equality)."""
        s0, u0, slope, any_curved = self._linear()
        k = np.searchsorted(self.node_s, s, side="right") - 1
        np.maximum(k, 0, out=k)
        np.minimum(k, self.n_segments - 1, out=k)
        u = u0[k] + (s - s0[k]) * slope[k]
        if any_curved:
            curved = ~self.straight[k]
            if np.any(curved):
                kc = k[curved]
                tc = _solve_monotone_s(self, kc, s[curved])
                u[curved] = self._u_cubic(kc, tc)
        return u

    def _u_cubic(self, k: np.ndarray, t: np.ndarray) -> np.ndarray:
        mt = 1.0 - t
        return (mt * mt * mt) * self.p0[k, 0] + (3 * mt * mt * t) * self.c1[k, 0] + (3 * mt * t * t) * self.c2[k, 0] + (t * t * t) * self.p1[k, 0]

    # --- region test --------------------------------------------------------------------
    def u_at(self, s: np.ndarray) -> np.ndarray:
        """u of the path at ``s`` (monotone paths only); NaN outside [s_first, s_last]."""
        s = np.asarray(s, dtype=float)
        lo, hi = self.node_s[0], self.node_s[-1]
        u = self._u_inside(np.minimum(np.maximum(s, lo), hi))
        return np.where((s < lo) | (s > hi), np.nan, u)

    def contains(self, u: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Whether (u, s) lies in the solid region (boundary included)."""
        if self.monotone:
            up = self.u_at(s)
            with np.errstate(invalid="ignore"):
                return u <= up + ON_PATH_MM
        poly, index = self._region_polygon()
        return _winding_contains(poly, u, s, index)

    def _region_polygon(self) -> tuple[np.ndarray, SIndex]:
        cached = getattr(self, "_poly_cache", None)
        if cached is None:
            line = self.flatten()
            first, last = line[0], line[-1]
            poly = np.concatenate(
                [[first - (EXTENSION_MM, 0.0)], line, [last - (EXTENSION_MM, 0.0)], [first - (EXTENSION_MM, 0.0)]]
            )
            a, b = poly[:-1, 1], poly[1:, 1]
            cached = (poly, SIndex(np.minimum(a, b), np.maximum(a, b)))
            object.__setattr__(self, "_poly_cache", cached)
        return cached

    def u_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per segment, the u range of its control points (which bounds the segment)."""
        cached = getattr(self, "_ubounds_cache", None)
        if cached is None:
            ctrl_u = np.stack([self.p0[:, 0], self.c1[:, 0], self.c2[:, 0], self.p1[:, 0]], axis=1)
            cached = (ctrl_u.min(axis=1), ctrl_u.max(axis=1))
            object.__setattr__(self, "_ubounds_cache", cached)
        return cached

    def segment_index(self, pad: float) -> SIndex:
        """Segments binned by their s range (control points included) padded by ``pad``."""
        cache = getattr(self, "_sindex_cache", None)
        if cache is None:
            cache = {}
            object.__setattr__(self, "_sindex_cache", cache)
        if pad not in cache:
            ctrl_s = np.stack([self.p0[:, 1], self.c1[:, 1], self.c2[:, 1], self.p1[:, 1]], axis=1)
            cache[pad] = SIndex(ctrl_s.min(axis=1), ctrl_s.max(axis=1), pad)
        return cache[pad]

    # --- nearest points -------------------------------------------------------------------
    def nearest_on(self, k: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest point of segment ``k`` to points ``q`` (pairs, broadcast): (t, distance)."""
        a, b = self.p0[k], self.p1[k]
        ab = b - a
        den = np.einsum("...i,...i->...", ab, ab)
        tl = np.einsum("...i,...i->...", q - a, ab) / np.where(den > 0, den, 1.0)
        tl = np.where(tl < 1e-12, 0.0, np.where(tl > 1 - 1e-12, 1.0, tl))
        t = tl
        curved = ~self.straight[k]
        if np.any(curved):
            t = t.copy()
            t[curved] = _nearest_t_cubic(self, k[curved], q[curved])
        p = self.point(k, t)
        return t, np.hypot(p[..., 0] - q[..., 0], p[..., 1] - q[..., 1])


_TABLE_N = 64


def _s_table(path: CubicPath) -> tuple[np.ndarray, np.ndarray, float]:
    """Per curved segment, s at t = j / 64, offset so that all tables form one sorted array."""
    cached = getattr(path, "_stab_cache", None)
    if cached is None:
        curved = np.flatnonzero(~path.straight)
        rank = np.full(path.n_segments, -1)
        rank[curved] = np.arange(len(curved))
        tj = np.linspace(0.0, 1.0, _TABLE_N + 1)
        if len(curved):
            kk = np.repeat(curved[:, None], len(tj), axis=1)
            s_tab = path.point(kk, np.broadcast_to(tj, kk.shape))[..., 1]
            span = float(np.ptp(s_tab)) + 1.0
            s_tab = np.maximum.accumulate(s_tab, axis=1) + (np.arange(len(curved)) * span * 2)[:, None]
        else:
            s_tab, span = np.zeros((0, len(tj))), 1.0
        cached = (rank, s_tab.ravel(), span * 2)
        object.__setattr__(path, "_stab_cache", cached)
    return cached


def _s_cubic_coefficients(path: CubicPath) -> np.ndarray:
    """Per segment (A, B, C, D) with s(t) = ((A t + B) t + C) t + D, cached, (E, 4)."""
    cached = getattr(path, "_scoef_cache", None)
    if cached is None:
        a, b, c, d = path.p0[:, 1], path.c1[:, 1], path.c2[:, 1], path.p1[:, 1]
        cached = np.stack([-a + 3 * b - 3 * c + d, 3 * a - 6 * b + 3 * c, -3 * a + 3 * b, a], axis=1)
        object.__setattr__(path, "_scoef_cache", cached)
    return cached


def _solve_monotone_s(path: CubicPath, k: np.ndarray, s: np.ndarray) -> np.ndarray:
    """t in [0, 1] with s(t) = s on monotone cubic segments ``k``: a table guess, then Newton."""
    rank, s_flat, offset = _s_table(path)
    rk = rank[k]
    key = s + rk * offset
    n1 = _TABLE_N + 1
    j = np.searchsorted(s_flat, key, side="right") - 1
    j = np.minimum(np.maximum(j, rk * n1), rk * n1 + _TABLE_N - 1)
    s_a, s_b = s_flat[j], s_flat[j + 1]
    span = s_b - s_a
    frac = np.minimum(np.maximum((key - s_a) / np.where(span > 0, span, 1.0), 0.0), 1.0)
    t = ((j - rk * n1) + frac) * (1.0 / _TABLE_N)
    coef = _s_cubic_coefficients(path)[k]
    A, B, C, D = coef[:, 0], coef[:, 1], coef[:, 2], coef[:, 3] - s
    A3, B2 = 3 * A, 2 * B
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(3):
            f = ((A * t + B) * t + C) * t + D
            fp = (A3 * t + B2) * t + C
            t = np.minimum(np.maximum(np.where(fp > 0, t - f / fp, t), 0.0), 1.0)
    return t


def _nearest_t_cubic(path: CubicPath, k: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Parameter of the nearest point on cubic segments ``k`` to points ``q``."""
    ts = np.linspace(0.0, 1.0, 33)
    pts = path.point(np.repeat(k[:, None], len(ts), axis=1), np.broadcast_to(ts, (len(k), len(ts))))
    d2 = ((pts - q[:, None, :]) ** 2).sum(axis=-1)
    t = ts[np.argmin(d2, axis=1)]
    for _ in range(5):  # from a 1/32 grid start, Newton reaches machine precision in 4
        p = path.point(k, t)
        d1 = path.derivative(k, t)
        tt = t[:, None]
        mt = 1 - tt
        a, b, c, d = path.p0[k], path.c1[k], path.c2[k], path.p1[k]
        d2v = 6 * mt * (c - 2 * b + a) + 6 * tt * (d - 2 * c + b)
        diff = p - q
        g = (diff * d1).sum(axis=1)
        h = (d1 * d1).sum(axis=1) + (diff * d2v).sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(h > 0, g / h, 0.0)
        t = np.clip(t - step, 0.0, 1.0)
    # The ends compete too (the nearest point may be an end point of the segment).
    cand = np.stack([t, np.zeros_like(t), np.ones_like(t)], axis=1)
    kk = np.repeat(k[:, None], 3, axis=1)
    pc = path.point(kk, cand)
    dc = ((pc - q[:, None, :]) ** 2).sum(axis=-1)
    return cand[np.arange(len(k)), np.argmin(dc, axis=1)]


class SIndex:
    """Items (segments) binned by their s range, for finding those that overlap a query s.

    ``query(s)`` returns an (n, K) array of item indices (-1 for none) that contains every
    item whose [s_min - pad, s_max + pad] holds s (and a few neighbours). This keeps the
    non-monotone region test and nearest-point search at a handful of segments per point.
    """

    def __init__(self, s_min: np.ndarray, s_max: np.ndarray, pad: float = 0.0) -> None:
        lo = float(np.min(s_min)) - pad
        hi = float(np.max(s_max)) + pad
        n_bins = int(min(8192, max(16, 4 * len(s_min))))
        self.lo = lo
        self.width = max((hi - lo) / n_bins, 1e-9)
        self.n_bins = n_bins
        b0 = np.clip(((s_min - pad - lo) / self.width).astype(int), 0, n_bins - 1)
        b1 = np.clip(((s_max + pad - lo) / self.width).astype(int), 0, n_bins - 1)
        span = b1 - b0 + 1
        item = np.repeat(np.arange(len(s_min)), span)
        bins = np.repeat(b0, span) + (np.arange(span.sum()) - np.repeat(np.cumsum(span) - span, span))
        order = np.lexsort((item, bins))
        item, bins = item[order], bins[order]
        counts = np.bincount(bins, minlength=n_bins)
        k = max(1, int(counts.max()))
        start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        slot = np.arange(len(bins)) - start[bins]
        table = np.full((n_bins, k), -1, dtype=np.int64)
        table[bins, slot] = item
        self.table = table

    def query(self, s: np.ndarray) -> np.ndarray:
        b = np.clip(((np.asarray(s) - self.lo) / self.width).astype(int), 0, self.n_bins - 1)
        return self.table[b]


def _winding_contains(poly: np.ndarray, u: np.ndarray, s: np.ndarray, index: SIndex) -> np.ndarray:
    """Non-zero winding test of points against a closed polygon (last point == first).

    A ray toward +u from the point crosses only edges whose s range holds the point's s, so
    only those (from ``index``) are examined.
    """
    shape = np.shape(u)
    uq = np.ravel(u)
    sq = np.ravel(s)
    cand = index.query(sq)  # (n, K)
    ok = cand >= 0
    e = np.where(ok, cand, 0)
    a = poly[:-1][e]
    b = poly[1:][e]
    S = sq[:, None]
    U = uq[:, None]
    cross = (b[..., 0] - a[..., 0]) * (S - a[..., 1]) - (U - a[..., 0]) * (b[..., 1] - a[..., 1])
    up = ok & (a[..., 1] <= S) & (b[..., 1] > S) & (cross > 0)
    down = ok & (a[..., 1] > S) & (b[..., 1] <= S) & (cross < 0)
    return ((up.sum(axis=1) - down.sum(axis=1)) != 0).reshape(shape)


def round_corners(points: np.ndarray, r_mm: float = ROUND_R_MM, h_mm: float = ROUND_HANDLE_MM) -> CubicPath:
    """The sandbox's corner rounding of a polyline, reproduced including its quirks.

    An interior vertex at arc-length offset os is replaced by the points at os - r and os + r
    (offsets on the original polyline), the first with handleOut = h x the unit tangent there,
    the second with handleIn = -h x the unit tangent there, when os - r > 0 and os + r is
    before the next vertex; otherwise the vertex is kept. When os - r falls before the
    previous vertex, the sandbox's index shift makes the first point a copy of the previous
    vertex (carrying the handle); that is reproduced.
    """
    pts = np.asarray(points, dtype=float)
    n = len(pts)
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    os_ = np.concatenate([[0.0], np.cumsum(seg_len)])
    unit = seg / np.where(seg_len > 0, seg_len, 1.0)[:, None]
    i = np.arange(1, n - 1)
    os1 = os_[i] - r_mm
    os2 = os_[i] + r_mm
    fillet = (os1 > 0) & (os2 < os_[i + 1])
    # Segment holding os1 / os2: the first whose end offset exceeds it (Paper's getLocationAt).
    c1 = np.clip(np.searchsorted(os_[1:], os1, side="right"), 0, n - 2)
    c2 = np.clip(np.searchsorted(os_[1:], os2, side="right"), 0, n - 2)
    pa = pts[c1] + (os1 - os_[c1])[:, None] * unit[c1]
    pa = np.where((c1 == i - 1)[:, None], pa, pts[np.maximum(i - 1, 0)])
    pb = pts[c2] + (os2 - os_[c2])[:, None] * unit[c2]
    ha_out = h_mm * unit[c1]
    hb_in = -h_mm * unit[c2]

    # Interleave: every interior vertex gives one node (kept) or two (fillet).
    count = np.where(fillet, 2, 1)
    m = 2 + int(count.sum())
    point = np.zeros((m, 2))
    hin = np.zeros((m, 2))
    hout = np.zeros((m, 2))
    start = 1 + np.concatenate([[0], np.cumsum(count)[:-1]])
    point[0], point[-1] = pts[0], pts[-1]
    kept = ~fillet
    point[start[kept]] = pts[i[kept]]
    fa = start[fillet]
    point[fa] = pa[fillet]
    hout[fa] = ha_out[fillet]
    point[fa + 1] = pb[fillet]
    hin[fa + 1] = hb_in[fillet]
    return CubicPath.from_nodes(point, hin, hout)


def fillet_corners(points: np.ndarray, r_mm: float = ROUND_R_MM, h_mm: float = ROUND_HANDLE_MM) -> CubicPath:
    """The sandbox's corner rounding without its quirks: the geometry of a real cut edge.

    Like :func:`round_corners`, an interior vertex whose two segments are both longer than
    ``r_mm`` becomes a cubic fillet from the point ``r`` before it to the point ``r`` after it
    (along those segments), with handles of ``h`` along them; other vertices are kept. Unlike
    the sandbox, the first fillet point always lies on the previous segment (no index shift),
    and where two fillets would overlap on a segment shorter than 2 ``r_mm`` both shrink to half
    of it (``r`` and ``h`` scaled together, so the fillet keeps its shape): the path never
    backtracks and stays a function u(s).
    """
    pts = np.asarray(points, dtype=float)
    n = len(pts)
    if n < 3 or r_mm <= 0:
        return CubicPath.polyline(pts)
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    unit = seg / np.where(seg_len > 0, seg_len, 1.0)[:, None]
    prev_len, next_len = seg_len[:-1], seg_len[1:]
    fillet = np.concatenate([[False], (prev_len > r_mm) & (next_len > r_mm), [False]])
    # A segment shared by two fillets gives each at most half of its length.
    avail = np.where(fillet[:-1] & fillet[1:], seg_len / 2, seg_len)  # per segment
    i = np.flatnonzero(fillet)
    r_i = np.minimum(r_mm, np.minimum(avail[i - 1], avail[i]))
    h_i = h_mm * r_i / r_mm
    pa = pts[i] - r_i[:, None] * unit[i - 1]
    pb = pts[i] + r_i[:, None] * unit[i]

    count = np.where(fillet, 2, 1)
    count[0] = count[-1] = 1
    m = int(count.sum())
    point = np.zeros((m, 2))
    hin = np.zeros((m, 2))
    hout = np.zeros((m, 2))
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    kept = ~fillet
    point[start[kept]] = pts[kept]
    fa = start[i]
    point[fa] = pa
    hout[fa] = h_i[:, None] * unit[i - 1]
    point[fa + 1] = pb
    hin[fa + 1] = -h_i[:, None] * unit[i]
    # Two fillets that meet in the middle of a segment share that node.
    dup = np.flatnonzero(np.hypot(*(point[1:] - point[:-1]).T) < 1e-9)
    if dup.size:
        hout[dup] = hout[dup + 1]
        point[dup] = 0.5 * (point[dup] + point[dup + 1])
        keep = np.ones(m, dtype=bool)
        keep[dup + 1] = False
        point, hin, hout = point[keep], hin[keep], hout[keep]
    return CubicPath.from_nodes(point, hin, hout)


def flatten_monotone(path: CubicPath, tol_mm: float = 1e-4) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Chords of ``path`` within ``tol_mm`` of it: (points (M, 2), segment k, t0, t1) per chord.

    Lines are kept as one chord; a cubic gets n chords with n from its control polygon's
    turning (the sagitta of a chord spanning length l and turning a is about l a / 8).
    """
    straight = path.straight
    ctrl = np.stack([path.p0, path.c1, path.c2, path.p1], axis=1)
    legs = np.diff(ctrl, axis=1)
    leg_len = np.hypot(legs[..., 0], legs[..., 1])
    ang = np.arctan2(legs[..., 1], legs[..., 0])
    turn = np.abs(np.angle(np.exp(1j * np.diff(ang, axis=1)))).sum(axis=1)
    length = leg_len.sum(axis=1)
    n = np.where(straight, 1, np.maximum(2, np.ceil(np.sqrt(length * turn / (8 * tol_mm))))).astype(int)
    k = np.repeat(np.arange(path.n_segments), n)
    j = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    nk = n[k]
    t0 = j / nk
    t1 = (j + 1) / nk
    pts = np.vstack([path.p0[:1], path.point(k, t1)])
    return pts, k, t0, t1
