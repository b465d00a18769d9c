"""Press / release / rest of a whole imported recording, from its displacement alone.

Live acquisition labels samples causally (:mod:`station.acquire.segment`), so its labels lag a
turn by the hysteresis and call any pause longer than 0.25 s a rest. An imported file is a
finished recording, often slow (a motorised stand at 0.05 mm/s moves 0.005 mm per sample and
stands still between counts), so it is split offline instead:

- the turning points are the extremes of a zigzag with a hysteresis ``h`` chosen from the data
  (1.5 counts of the displacement resolution, 1 % of the travel, or 8 × the noise, whichever
  is largest), so resolution steps and jitter never make a turn;
- a hold at a turn stays with the stroke that reached it: a release starts right after the
  last sample at the bottom (the rule :func:`station.model.curves.refine_turns` applies to
  live runs, so imported and recorded runs split alike);
- rest is the time spent at a low turning point (within half a count, or 3 × the noise)
  before, between and after the cycles; a press starts at its last rest sample and a release
  ends at its first.

Labels use the same codes as live runs: +1 press, -1 release, 0 rest; strokes are numbered
from 1 and rest keeps the number of the stroke it follows; a cycle is a press and the release
after it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PRESS, RELEASE, REST = 1, -1, 0


@dataclass(frozen=True)
class StrokeSplit:
    direction: np.ndarray
    """int8 per sample: +1 press, -1 release, 0 rest."""
    stroke: np.ndarray
    """int32 per sample: stroke number (rest keeps the previous one; 0 before the first)."""
    cycles: int
    hysteresis_mm: float
    turns: tuple[int, ...]
    """Where each stroke's segment starts (alternating low and high turns)."""


def resolution_mm(disp_mm: np.ndarray) -> float:
    """The smallest step between samples, mm (the file's displacement resolution)."""
    steps = np.abs(np.diff(disp_mm))
    steps = steps[steps > 1e-12]
    return float(steps.min()) if steps.size else 0.0


def choose_hysteresis_mm(disp_mm: np.ndarray) -> float:
    span = float(np.ptp(disp_mm)) if disp_mm.size else 0.0
    noise = _noise_mm(disp_mm)
    return max(1.5 * resolution_mm(disp_mm), 0.01 * span, 8 * noise, 1e-6)


def _noise_mm(disp_mm: np.ndarray) -> float:
    second = np.diff(disp_mm, 2)
    if second.size == 0:
        return 0.0
    return 1.4826 * float(np.median(np.abs(second - np.median(second)))) / np.sqrt(6)


def _zigzag(x: np.ndarray, h: float) -> tuple[list[int], list[int]]:
    """Alternating extremes that differ by more than ``h``: their indices and kinds (+1 high,
    -1 low), from the first sample to the last."""
    turns, kinds = [0], [0]
    ext = 0
    trend = 0  # +1 rising, -1 falling, 0 not moved yet
    for i in range(1, x.size):
        v = x[i]
        if trend == 0:
            if abs(v - x[0]) > h:
                trend = 1 if v > x[0] else -1
                kinds[0] = -trend
                ext = i
        elif trend == 1:
            if v > x[ext]:
                ext = i
            elif v < x[ext] - h:
                turns.append(ext)
                kinds.append(1)
                trend, ext = -1, i
        else:
            if v < x[ext]:
                ext = i
            elif v > x[ext] + h:
                turns.append(ext)
                kinds.append(-1)
                trend, ext = 1, i
    if trend != 0 and turns[-1] != x.size - 1:
        turns.append(x.size - 1)
        kinds.append(trend)
    return turns, kinds


#: A back-and-forth smaller than this share of the largest stroke is a wobble, not a stroke.
MIN_STROKE_SHARE = 0.1


def _drop_wobbles(x: np.ndarray, turns: list[int], kinds: list[int]) -> tuple[list[int], list[int]]:
    """Remove interior pairs of turns whose swing is under MIN_STROKE_SHARE of the largest
    swing, then put every interior turn back on the extreme between its neighbours."""
    turns, kinds = list(turns), list(kinds)
    while len(turns) > 3:
        swings = np.abs(np.diff(x[turns]))
        inner = swings[1:-1]
        if inner.size == 0:
            break
        k = int(np.argmin(inner)) + 1
        if inner[k - 1] >= MIN_STROKE_SHARE * swings.max():
            break
        del turns[k:k + 2], kinds[k:k + 2]
    for k in range(1, len(turns) - 1):
        lo, hi = turns[k - 1], turns[k + 1]
        window = x[lo:hi + 1]
        turns[k] = lo + int(np.argmax(window) if kinds[k] == 1 else np.argmin(window))
    return turns, kinds


def _dwell_end(x: np.ndarray, i: int, hi: int, tol: float) -> int:
    """The last sample from ``i`` up to ``hi`` (the next turn) that reads the extreme
    ``x[i]`` (within ``tol``): the end of a hold at a turning point, even if a count flickers
    during the hold."""
    at = np.flatnonzero(np.abs(x[i:hi + 1] - x[i]) <= tol)
    return i + int(at[-1])


def split_strokes(disp_mm: np.ndarray) -> StrokeSplit:
    """Split a whole recording into press, release and rest (see the module docstring)."""
    x = np.asarray(disp_mm, dtype=float)
    n = x.size
    direction = np.zeros(n, dtype="i1")
    stroke = np.zeros(n, dtype="i4")
    if n < 2 or not np.all(np.isfinite(x)):
        finite = np.isfinite(x)
        if n >= 2 and finite.sum() >= 2:  # interpolate holes for the split only
            idx = np.arange(n)
            x = np.interp(idx, idx[finite], x[finite])
        else:
            return StrokeSplit(direction, stroke, 0, 0.0, ())
    h = choose_hysteresis_mm(x)
    tol = 0.5 * resolution_mm(x)
    band = min(h, max(0.5 * resolution_mm(x), 3 * _noise_mm(x)))
    turns, kinds = _drop_wobbles(x, *_zigzag(x, h))
    if len(turns) < 2:
        return StrokeSplit(direction, stroke, 0, h, tuple(turns))
    # A hold at a turn stays with the stroke that reached it: a release starts right after the
    # last sample at the bottom, a press at the last sample of the rest before it.
    starts = []
    for k, t in enumerate(turns):
        hi = turns[k + 1] if k + 1 < len(turns) else n - 1
        if 0 < k < len(turns) - 1:
            end = _dwell_end(x, t, hi, tol)
            t = end + 1 if kinds[k] == 1 else end
        starts.append(t)
    number = 0
    cycles = 0
    last_press = 0
    for k in range(len(turns) - 1):
        a, b = starts[k], starts[k + 1]
        rising = kinds[k] == -1
        seg = np.arange(a, b + (1 if k == len(turns) - 2 else 0))
        if seg.size == 0:
            continue
        low = x[turns[k]] if rising else x[turns[k + 1]]
        moving = x[seg] > low + band
        if not moving.any():
            stroke[seg] = number
            continue
        number += 1
        if rising:
            last_press = number
            # The stroke starts at the last sample still at rest (its start point).
            first = max(int(np.argmax(moving)) - 1, 0)
            direction[seg[first:]] = PRESS
            stroke[seg[:first]] = number - 1
            stroke[seg[first:]] = number
        else:
            if last_press == number - 1 and last_press:
                cycles += 1
            # ...and ends at the first sample back at rest.
            last = min(len(moving) - int(np.argmax(moving[::-1])) + 1, len(moving))
            direction[seg[:last]] = RELEASE
            stroke[seg] = number
    return StrokeSplit(direction, stroke, cycles, h, tuple(starts))
