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

*Lead-in*: a run may start mid-stroke (the slider half pressed, or a rig that cycles on its
own), and a partial press is not a cycle. So the first counted press must start from the
slider's rest position: from a rest (still for ``rest_s``), or from the bottom of a release,
no more than ``start_tolerance_mm`` above the lowest displacement seen so far. Everything
before that is lead-in: stored like any sample, labelled direction 0 and stroke
:data:`LEAD_IN` (-1), which the analyses (they use the +1/-1 samples) and the cycle count
ignore. The rest from which the first press starts is ordinary rest (stroke 0). A still
window at the start of a run is taken as rest, so a run that starts at rest has only
``rest_s`` of lead-in.

Labels therefore lag a turning point by at most ``hysteresis_mm`` of travel, and a rest by
``rest_s``; the samples in that lag keep the previous label. Samples whose displacement is
NaN (pot unplugged) keep the current label.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PRESS, RELEASE, REST = 1, -1, 0

#: The ``stroke`` of lead-in samples (direction 0): before the first press that starts at rest.
LEAD_IN = -1


@dataclass(frozen=True)
class SegmentParams:
    hysteresis_mm: float = 0.05
    rest_s: float = 0.25
    #: The first counted press starts at most this far above the lowest displacement seen (mm).
    start_tolerance_mm: float = 0.2


class Segmenter:
    """Streaming labeller; feed blocks in time order with :meth:`label`.

    ``direction``, ``stroke`` and ``cycles`` are the labels and count so far (``stroke`` is
    the last counted stroke, 0 during the lead-in); ``lead_in`` is True until the first
    counted press starts.
    """

    def __init__(self, params: SegmentParams = SegmentParams()) -> None:
        self.params = params
        self.direction = REST
        self.stroke = 0
        self.cycles = 0
        self.lead_in = True
        self._label_stroke = LEAD_IN  # what the current sample gets; -1 during the lead-in
        self._motion = REST  # the slider's own direction, lead-in or not
        self._settled = False  # the current rest has been still for rest_s
        self._extreme = math.nan  # running max while pressing, min while releasing, rest position
        self._lowest = math.nan  # lowest displacement seen (mm)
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
            stroke[i] = self._label_stroke
        return direction, stroke

    def _step(self, t: float, d: float, h: float, rest_s: float) -> None:
        if not d >= self._lowest:  # also the first sample (NaN)
            self._lowest = d
        if self._anchor != self._anchor or abs(d - self._anchor) > h:
            self._anchor, self._anchor_t = d, t  # moved: restart the still window
            moved = True
        else:
            moved = False
        state = self._motion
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
        if not moved and not self._settled and t - self._anchor_t >= rest_s:
            self._motion = REST
            self._settled = True
            self._extreme = self._anchor
            self.direction = REST
            if self.lead_in and self._at_rest_position(self._anchor):
                self._label_stroke = 0

    def _at_rest_position(self, d: float) -> bool:
        return d <= self._lowest + self.params.start_tolerance_mm

    def _start(self, direction: int, d: float) -> None:
        came_from = self._motion
        from_mm = self._extreme  # where this stroke starts: the rest or the turning point
        settled = self._settled
        self._motion = direction
        self._settled = False
        self._extreme = d
        if self.lead_in:
            # Only a press from a seen rest or a release's bottom, at the rest position, is
            # whole; a press out of the run's first moments may have begun before it.
            from_rest = (direction == PRESS and (settled or came_from == RELEASE)
                         and self._at_rest_position(from_mm))
            if not from_rest:
                self._label_stroke = LEAD_IN
                return
            self.lead_in = False
        self.direction = direction
        self.stroke += 1
        self._label_stroke = self.stroke
        if direction == PRESS:
            self._last_press_stroke = self.stroke
        elif self._last_press_stroke == self.stroke - 1 and self._last_press_stroke:
            self.cycles += 1


def segment(time_s: np.ndarray, disp_mm: np.ndarray, params: SegmentParams = SegmentParams()) -> tuple[np.ndarray, np.ndarray, int]:
    """Label a whole recording: (direction, stroke, cycles). Same rule as :class:`Segmenter`."""
    seg = Segmenter(params)
    direction, stroke = seg.label(np.asarray(time_s, dtype="f8"), np.asarray(disp_mm, dtype="f8"))
    return direction, stroke, seg.cycles
