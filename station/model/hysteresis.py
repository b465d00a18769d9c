"""Hysteresis as the loop area ∮F dx of each complete press/release cycle, on the samples.

One definition for every consumer (key points, the comparison, the batch, the report tables
and the CSVs): for each complete cycle, the samples from the start of its press stroke to the
end of its release stroke are integrated in recording order by trapezoids, F dx, and the loop
is closed by a straight segment from the last sample back to the first. The press (dx > 0)
adds the work put in, the release (dx < 0) subtracts the work given back, so the result is the
energy lost per cycle, N·mm (positive when the release force lies below the press force).

Nothing is binned or interpolated onto a grid, so the value does not depend on how densely the
stroke was sampled beyond the trapezoid rule's own error (second order in the step).

A cycle is complete when its press covers at least ``min_span`` of the run's displacement span
and its release comes back to within ``return_tol`` of that span of where the press started.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from station.model.curves import PRESS, RELEASE, REST, refine_turns

#: A cycle's press must cover this share of the run's displacement span (tremor is no cycle).
MIN_CYCLE_SPAN = 0.5
#: ... and its release must come back to within this share of the span of the press's start.
RETURN_TOLERANCE = 0.1


@dataclass(frozen=True)
class Hysteresis:
    """Loop areas of a run's complete cycles."""

    cycles: tuple[tuple[int, int], ...]
    """Sample index ranges [start, stop) of the complete cycles."""
    areas_nmm: tuple[float, ...]
    """∮F dx of each complete cycle, N·mm."""

    @property
    def mean_nmm(self) -> float | None:
        """Mean loop area over the complete cycles, N·mm (None without a complete cycle)."""
        return float(np.mean(self.areas_nmm)) if self.areas_nmm else None


def loop_area_nmm(disp_mm: np.ndarray, force_n: np.ndarray) -> float:
    """∮F dx of the closed path through the samples in order (trapezoids, closed by a straight
    segment from the last sample to the first), N·mm. Non-finite samples are dropped."""
    x = np.asarray(disp_mm, dtype=float)
    f = np.asarray(force_n, dtype=float)
    ok = np.isfinite(x) & np.isfinite(f)
    x, f = x[ok], f[ok]
    if x.size < 3:
        return 0.0
    xc = np.append(x, x[0])
    fc = np.append(f, f[0])
    return float(np.sum(0.5 * (fc[1:] + fc[:-1]) * np.diff(xc)))


def _runs(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """(start, stop, label) of the runs of equal labels."""
    if labels.size == 0:
        return []
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate(([0], change))
    stops = np.concatenate((change, [labels.size]))
    return [(int(a), int(b), int(labels[a])) for a, b in zip(starts, stops)]


def cycle_spans(disp_mm: np.ndarray, direction: np.ndarray | None, *,
                min_span: float = MIN_CYCLE_SPAN, return_tol: float = RETURN_TOLERANCE
                ) -> tuple[tuple[int, int], ...]:
    """Sample ranges [start, stop) of the complete press/release cycles of a run.

    With direction labels (+1 press, -1 release; turns refined as in
    :func:`~station.model.curves.refine_turns`) a cycle is a press stroke and the release
    stroke that follows it (rest samples between them belong to the cycle). Without labels,
    or with no press label, the run is one candidate cycle: up to its deepest sample, then back.
    """
    x = np.asarray(disp_mm, dtype=float)
    finite = np.isfinite(x)
    if np.count_nonzero(finite) < 3:
        return ()
    span = float(np.nanmax(x) - np.nanmin(x))
    if not span > 0:
        return ()
    candidates: list[tuple[int, int, int]] = []  # (press start, press stop, release stop)
    labels = None if direction is None else refine_turns(x, np.asarray(direction))
    if labels is not None and np.any(labels == PRESS):
        moving = [r for r in _runs(labels) if r[2] != REST]
        for (a, b, here), (c, d, nxt) in zip(moving, moving[1:]):
            if here == PRESS and nxt == RELEASE:
                candidates.append((a, b, d))
    else:
        i = int(np.nanargmax(x))
        candidates.append((0, i + 1, x.size))
    out = []
    for a, b, d in candidates:
        press = x[a:b][np.isfinite(x[a:b])]
        rel = x[b:d][np.isfinite(x[b:d])]
        if press.size < 2 or rel.size < 1:
            continue
        p_lo, p_hi = float(press.min()), float(press.max())
        if p_hi - p_lo < min_span * span:
            continue
        if float(rel.min()) > p_lo + return_tol * span:
            continue  # the release never came back: an unfinished cycle
        out.append((a, d))
    return tuple(out)


def hysteresis(disp_mm: np.ndarray, force_n: np.ndarray, direction: np.ndarray | None = None,
               *, min_span: float = MIN_CYCLE_SPAN, return_tol: float = RETURN_TOLERANCE
               ) -> Hysteresis:
    """Loop area ∮F dx of every complete cycle of a run (displacement mm, force N)."""
    x = np.asarray(disp_mm, dtype=float)
    f = np.asarray(force_n, dtype=float)
    spans = cycle_spans(x, direction, min_span=min_span, return_tol=return_tol)
    return Hysteresis(spans, tuple(loop_area_nmm(x[a:b], f[a:b]) for a, b in spans))
