"""Stroke segmentation: press / release / rest from displacement, sample by sample.

The rule, causal so it can label samples as they arrive:

- *direction* follows displacement with hysteresis: while pressing (+1) the running maximum
  is tracked and the state turns to release (-1) once displacement falls ``hysteresis_mm``
  below it (and symmetrically for release -> press);
- *rest* (0): displacement has stayed within ``hysteresis_mm`` for ``rest_s``; motion out of
  that band starts a new stroke in the direction it moves;
- *stroke* numbers each press or release, from 1; rest samples keep the number of the stroke
  they follow (0 before the first);
- a *cycle* is a press followed by a release (counted when that release starts).

Labels therefore lag a turning point by at most ``hysteresis_mm`` of travel, and a rest by
``rest_s``; the samples in that lag keep the previous label. Samples whose displacement is
NaN (pot unplugged) keep the current label.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PRESS, RELEASE, REST = 1, -1, 0


@dataclass(frozen=True)
class SegmentParams:
    hysteresis_mm: float = 0.05
    rest_s: float = 0.25


class Segmenter:
    """Streaming labeller; feed blocks in time order with :meth:`label`."""

    def __init__(self, params: SegmentParams = SegmentParams()) -> None:
        self.params = params
        self.direction = REST
        self.stroke = 0
        self.cycles = 0
        self._extreme = math.nan  # running max while pressing, min while releasing
        self._anchor = math.nan  # where the current still window began (mm)
        self._anchor_t = math.nan
        self._last_press_stroke = 0

    def label(self, time_s: np.ndarray, disp_mm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Direction (int8) and stroke (int32) for each sample of a block."""
        n = len(time_s)
        direction = np.empty(n, dtype="i1")
        stroke = np.empty(n, dtype="i4")
        h = self.params.hysteresis_mm
        rest_s = self.params.rest_s
        for i, (t, d) in enumerate(zip(time_s.tolist(), disp_mm.tolist())):
            if d == d:  # not NaN
                self._step(t, d, h, rest_s)
            direction[i] = self.direction
            stroke[i] = self.stroke
        return direction, stroke

    def _step(self, t: float, d: float, h: float, rest_s: float) -> None:
        if self._anchor != self._anchor or abs(d - self._anchor) > h:
            self._anchor, self._anchor_t = d, t  # moved: restart the still window
            moved = True
        else:
            moved = False
        state = self.direction
        if state == PRESS:
            if d > self._extreme:
                self._extreme = d
            elif d < self._extreme - h:
                self._start(RELEASE, d)
        elif state == RELEASE:
            if d < self._extreme:
                self._extreme = d
            elif d > self._extreme + h:
                self._start(PRESS, d)
        else:
            if self._extreme != self._extreme:
                self._extreme = d  # the rest position
            elif d > self._extreme + h:
                self._start(PRESS, d)
            elif d < self._extreme - h:
                self._start(RELEASE, d)
        if not moved and state != REST and t - self._anchor_t >= rest_s:
            self.direction = REST
            self._extreme = self._anchor

    def _start(self, direction: int, d: float) -> None:
        self.direction = direction
        self.stroke += 1
        self._extreme = d
        if direction == PRESS:
            self._last_press_stroke = self.stroke
        elif self._last_press_stroke == self.stroke - 1 and self._last_press_stroke:
            self.cycles += 1


def segment(time_s: np.ndarray, disp_mm: np.ndarray, params: SegmentParams = SegmentParams()) -> tuple[np.ndarray, np.ndarray, int]:
    """Label a whole recording: (direction, stroke, cycles). Same rule as :class:`Segmenter`."""
    seg = Segmenter(params)
    direction, stroke = seg.label(np.asarray(time_s, dtype="f8"), np.asarray(disp_mm, dtype="f8"))
    return direction, stroke, seg.cycles
