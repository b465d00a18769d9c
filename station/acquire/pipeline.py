"""From decoded wire samples to run rows: the pure core of the acquisition loop.

:class:`SampleProcessor` takes what :meth:`RigClient.read` returns (a
:class:`~station.acquire.protocol.Decoded`) and produces rows for the
:class:`~station.storage.writer.RunWriter`:

- sequence numbers and device ticks are unwrapped (:class:`SequenceTracker`); a new stream
  (the device rebooted, or streaming was restarted after a reconnect) continues the run's
  ``seq`` after the last stored one, so ``seq`` always increases and gaps stay visible;
- duplicates are dropped (a sample is stored once);
- counts become N and mm with the run's :class:`Calibration`;
- strokes are labelled by the streaming :class:`Segmenter`;
- boot notices and device errors become events.

No I/O, no threads: the acquisition thread and the decode benchmark both drive it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from station.acquire.calibration import Calibration
from station.acquire.protocol import BootNotice, Decoded, ErrorNotice, Reply, SequenceTracker
from station.acquire.segment import SegmentParams, Segmenter
from station.storage import layout


@dataclass(frozen=True)
class Event:
    kind: str
    detail: str
    time_s: float
    seq: int


@dataclass(frozen=True)
class Processed:
    rows: np.ndarray
    events: tuple[Event, ...] = field(default_factory=tuple)
    duplicates: int = 0


class SampleProcessor:
    """Stateful converter of decoded blocks into run rows (see the module docstring)."""

    def __init__(self, calibration: Calibration, segment_params: SegmentParams = SegmentParams()) -> None:
        self.calibration = calibration
        self.tracker = SequenceTracker()
        self.segmenter = Segmenter(segment_params)
        self._stream = -1
        self._seq_offset = 0
        self._last_seq = -1  # last stored run seq
        self._ticks0 = 0  # device ticks (unwrapped) at this stream's time origin
        self._time_offset_s = 0.0
        self._last_time_s = 0.0
        self._last_dt_s = 0.001  # last sample interval seen, for joining streams
        self._host_gap_s = 0.0
        self.duplicates = 0
        self.stored = 0

    @property
    def last_seq(self) -> int:
        return self._last_seq

    @property
    def last_time_s(self) -> float:
        return self._last_time_s

    def new_stream(self, *, gap_s: float = 0.0, reset: bool = False) -> None:
        """Streaming (re)started: the next samples begin a new stream of sequence numbers.

        ``gap_s`` is the host-measured time without samples (a reconnect), added to the run
        clock so ``time_s`` stays monotonic and roughly true.
        """
        self.tracker.restart(reset=reset)
        self._host_gap_s = max(0.0, gap_s)

    def process(self, decoded: Decoded) -> Processed:
        """Rows for every new valid sample of ``decoded``, in wire order, plus events."""
        samples = decoded.samples
        parts: list[np.ndarray] = []
        events: list[Event] = []
        lo = 0
        for message in decoded.messages:
            hi = message.at_sample
            if hi > lo:
                parts.append(self._rows(samples[lo:hi]))
                lo = hi
            if isinstance(message, BootNotice):
                self.tracker.restart(reset=True)
                events.append(Event("reset", "the rig restarted (boot notice)", self._last_time_s, self._last_seq))
            elif isinstance(message, Reply) and message.command == "start":
                self.tracker.restart()
            elif isinstance(message, ErrorNotice):
                events.append(Event("device-error", f"{message.code}: {message.message}"[:240],
                                    self._last_time_s, self._last_seq))
        if len(samples) > lo:
            parts.append(self._rows(samples[lo:]))
        parts = [p for p in parts if len(p)]
        rows = parts[0] if len(parts) == 1 else (np.concatenate(parts) if parts else layout.empty_rows(0))
        return Processed(rows=rows, events=tuple(events))

    def _rows(self, samples: np.ndarray) -> np.ndarray:
        tracked = self.tracker.update(samples)
        stream = int(tracked.stream[0])
        if stream != self._stream:
            first = self._stream < 0
            self._stream = stream
            self._seq_offset = 0 if first else self._last_seq + 1
            self._ticks0 = int(tracked.ticks_ms[0])
            # A new stream starts one sample interval (or the measured gap) after the last one.
            step = max(self._host_gap_s, self._last_dt_s)
            self._time_offset_s = 0.0 if first else self._last_time_s + step
            self._host_gap_s = 0.0
        seq = tracked.seq + self._seq_offset
        keep = seq > self._last_seq
        if not keep.all():
            # duplicates (seq repeated): keep only the first copy, which is already stored
            keep &= np.concatenate(([True], np.diff(seq) > 0))
            self.duplicates += int(np.count_nonzero(~keep))
            samples, seq, ticks = samples[keep], seq[keep], tracked.ticks_ms[keep]
        else:
            ticks = tracked.ticks_ms
        n = len(samples)
        rows = layout.empty_rows(n)
        if not n:
            return rows
        cal = self.calibration
        time_s = (ticks - self._ticks0) / 1000.0 + self._time_offset_s
        a0, a1, a2 = samples["a0"], samples["a1"], samples["a2"]
        disp = cal.disp_mm(a1, a2)
        rows["time_s"] = time_s
        rows["seq"] = seq
        rows["force_n"] = cal.force_n(a0)
        rows["disp_mm"] = disp
        rows["raw_force"] = a0
        rows["raw_displacement"] = a1
        rows["raw_supply"] = a2
        rows["contact"] = samples["contact"]
        direction, stroke = self.segmenter.label(time_s, disp)
        rows["direction"] = direction
        rows["stroke"] = stroke
        self._last_seq = int(seq[-1])
        if n >= 2 and time_s[-1] > time_s[-2]:
            self._last_dt_s = float(time_s[-1] - time_s[-2])
        self._last_time_s = float(time_s[-1])
        self.stored += n
        return rows
