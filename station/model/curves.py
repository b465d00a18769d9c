"""Measured FD curves: press/release split, zero alignment and resampling onto a grid.

Shared by the analyses (:mod:`~station.model.compare`, :mod:`~station.model.keypoints`,
:mod:`~station.model.batch`). Displacements are in mm from the rest position, forces in N.
Resampling is by bin means: a grid point gets the mean of the samples within half a step of it
and its sample count; a bin with no sample stays NaN (count 0). Nothing is interpolated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from station.errors import AnalysisError

PRESS, RELEASE, REST = 1, -1, 0


@dataclass(frozen=True)
class BinnedCurve:
    """A curve resampled onto a grid as bin means. Empty bins are NaN with count 0."""

    d_mm: np.ndarray
    """Bin centres (the grid), mm."""
    force_n: np.ndarray
    """Mean force per bin, N (NaN where count is 0)."""
    sd_n: np.ndarray
    """Sample SD of the force per bin, N (NaN where count < 2)."""
    count: np.ndarray
    """Samples per bin."""

    @property
    def filled(self) -> np.ndarray:
        return self.count > 0

    def force_at(self, d_mm: float) -> float | None:
        """Force at ``d_mm`` interpolated between the two filled bins around it, or None."""
        ok = self.filled
        if not np.any(ok):
            return None
        d, f = self.d_mm[ok], self.force_n[ok]
        if d_mm < d[0] or d_mm > d[-1]:
            return None
        return float(np.interp(d_mm, d, f))


def grid_edges(grid_mm: np.ndarray) -> np.ndarray:
    """Bin edges halfway between grid points (the end bins are as wide as their neighbours)."""
    g = np.asarray(grid_mm, dtype=float)
    if g.ndim != 1 or g.size < 2 or np.any(np.diff(g) <= 0):
        raise AnalysisError("resample: the grid must be increasing with at least two points")
    mid = 0.5 * (g[1:] + g[:-1])
    return np.concatenate(([g[0] - (mid[0] - g[0])], mid, [g[-1] + (g[-1] - mid[-1])]))


def bin_curve(disp_mm: np.ndarray, force_n: np.ndarray, grid_mm: np.ndarray) -> BinnedCurve:
    """Resample samples onto ``grid_mm`` as bin means with counts (no invented points)."""
    g = np.asarray(grid_mm, dtype=float)
    edges = grid_edges(g)
    x = np.asarray(disp_mm, dtype=float).ravel()
    y = np.asarray(force_n, dtype=float).ravel()
    ok = np.isfinite(x) & np.isfinite(y) & (x >= edges[0]) & (x < edges[-1])
    x, y = x[ok], y[ok]
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, g.size - 1)
    count = np.bincount(idx, minlength=g.size)
    s1 = np.bincount(idx, weights=y, minlength=g.size)
    s2 = np.bincount(idx, weights=y * y, minlength=g.size)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, s1 / np.maximum(count, 1), np.nan)
        var = (s2 - count * mean * mean) / np.maximum(count - 1, 1)
        sd = np.where(count > 1, np.sqrt(np.maximum(var, 0.0)), np.nan)
    return BinnedCurve(g, mean, sd, count)


def direction_masks(disp_mm: np.ndarray, direction: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Boolean masks of the press and release samples.

    Uses the run's ``direction`` column (+1 press, -1 release) when it labels any sample, with
    the turning points moved back to the deepest (shallowest) sample (:func:`refine_turns`);
    otherwise (data imported without labels) press is everything up to the deepest point and
    release everything after it.
    """
    x = np.asarray(disp_mm, dtype=float)
    if direction is not None:
        dirn = refine_turns(x, direction)
        press, release = dirn == PRESS, dirn == RELEASE
        if press.any():
            return press, release
    if x.size == 0 or not np.isfinite(x).any():
        return np.zeros(x.size, bool), np.zeros(x.size, bool)
    i = int(np.nanargmax(x))
    n = np.arange(x.size)
    return n <= i, n > i


def refine_turns(disp_mm: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Direction labels with each press→release turn right after the deepest sample of the
    press (and each release→press turn right after the shallowest sample of the release).

    The acquisition labels a turn only once the displacement has come back by its hysteresis,
    so the last few samples of a labelled press (and any rest label in between) already belong
    to the release and carry its force. The turn goes after the *last* sample at the extreme,
    so a hold there stays with the stroke that reached it. NaN displacements never move a turn.
    """
    d = np.asarray(direction).astype(np.int8, copy=True)
    x = np.asarray(disp_mm, dtype=float)
    if d.size < 2 or x.shape != d.shape:
        return d
    change = np.flatnonzero(d[1:] != d[:-1]) + 1
    runs = list(zip(np.concatenate(([0], change)).tolist(), np.concatenate((change, [d.size])).tolist()))
    moving = [(a, b, int(d[a])) for a, b in runs if d[a] != REST]
    for (a, _, here), (c, _, nxt) in zip(moving, moving[1:]):
        if here == nxt:
            continue
        seg = x[a:c]  # the stroke, and the rest labels between it and the next stroke
        if not np.isfinite(seg).any():
            continue
        ext = np.nanmax(seg) if here == PRESS else np.nanmin(seg)
        at = np.flatnonzero(np.abs(seg - ext) <= 1e-9)
        t = a + int(at[-1]) + 1
        # only the samples of the stroke itself and the lag-labelled rest after it move
        d[t:c] = np.where(d[t:c] == here, nxt, np.where(d[t:c] == REST, nxt, d[t:c]))
    return d


def rest_zero_mm(disp_mm: np.ndarray, direction: np.ndarray | None) -> float:
    """The displacement of the rest position, mm: the median of the rest samples before the
    first press at the level the presses start from, when there are any, otherwise the
    smallest press displacement."""
    x = np.asarray(disp_mm, dtype=float)
    press, _ = direction_masks(x, direction)
    if not press.any():
        return float(np.nanmin(x)) if x.size else 0.0
    first = int(np.argmax(press))
    start = float(np.nanmin(x[press]))
    if direction is not None:
        # A run that began mid-stroke opens with a lead-in labelled rest (the partial stroke,
        # station.acquire.segment): only rest samples near where the presses start count.
        band = 0.02 * float(np.nanmax(x) - np.nanmin(x))
        before = (np.asarray(direction)[:first] == REST) & (x[:first] <= start + band)
        if np.count_nonzero(before) >= 3:
            return float(np.nanmedian(x[:first][before]))
    return start


def ranges_of(mask: np.ndarray) -> list[tuple[int, int]]:
    """Contiguous runs of True as (first, last) index pairs, inclusive."""
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return []
    dm = np.diff(np.concatenate(([0], m.view(np.int8), [0])))
    starts = np.flatnonzero(dm == 1)
    ends = np.flatnonzero(dm == -1) - 1
    return [(int(a), int(b)) for a, b in zip(starts, ends)]


def area_between(d_mm: np.ndarray, upper_n: np.ndarray, lower_n: np.ndarray) -> float:
    """∫(upper − lower) dd over the grid, N·mm, by trapezoids within the runs of bins where
    both curves are defined (gaps are not bridged)."""
    d = np.asarray(d_mm, dtype=float)
    diff = np.asarray(upper_n, dtype=float) - np.asarray(lower_n, dtype=float)
    total = 0.0
    for a, b in ranges_of(np.isfinite(diff)):
        if b > a:
            total += float(np.trapezoid(diff[a : b + 1], d[a : b + 1]))
    return total
