"""The bench monitor: reads the rig while nothing is recorded, for readouts, tare and the
idle live trace.

It processes the stream exactly as a run does (:class:`~station.acquire.pipeline.SampleProcessor`:
calibration, sequence tracking, stroke labels) but stores nothing: it keeps the last
:data:`MONITOR_SAMPLES` rows in memory. A recording stops it and takes the client over.
"""

from __future__ import annotations

import threading
import time
from collections import deque

import numpy as np

from station.errors import DeviceError, StationError, TransportError
from station.workflow.readings import Trace

#: samples kept for the readouts, tare and the idle live trace (about 8 s at 250 SPS)
MONITOR_SAMPLES = 2000
#: how long :meth:`Monitor.stop` waits for the thread (each read returns within 0.1 s; this
#: bounds a starved machine, not a normal stop)
STOP_TIMEOUT_S = 30.0
#: run-row columns the monitor keeps, in the order of its (n, 7) windows
MONITOR_COLUMNS = ("force_n", "disp_mm", "direction", "raw_force", "raw_displacement",
                   "raw_supply", "time_s")


class Monitor:
    """One monitoring session on ``client`` (started streaming; :meth:`stop` ends it)."""

    def __init__(self, client, calibration) -> None:
        from station.acquire.pipeline import SampleProcessor

        self.client = client
        self.processor = SampleProcessor(calibration)
        self.processor.new_stream()
        self.lost: str | None = None
        """Why the rig stopped answering, once it has."""
        self.rate_sps = 0.0
        self._ring: deque = deque(maxlen=MONITOR_SAMPLES)
        self._lock = threading.Lock()
        self._received = 0
        self._stop = threading.Event()
        client.start()
        self._thread = threading.Thread(target=self._loop, name="bench-monitor", daemon=True)
        self._thread.start()

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def set_calibration(self, calibration) -> None:
        """Use this calibration (a new tare) from the next block on."""
        self.processor.calibration = calibration

    def stop(self, timeout_s: float = STOP_TIMEOUT_S) -> bool:
        """End the session and stop streaming (unless the rig is gone). True once the thread
        has ended and the client is free again; False if it still runs after ``timeout_s``
        (the client is then left untouched: it still belongs to that thread)."""
        self._stop.set()
        self._thread.join(timeout=timeout_s)
        if self._thread.is_alive():
            return False
        if self.lost is None:
            try:
                self.client.stop()
            except StationError:
                pass
        return True

    def _loop(self) -> None:
        t_rate, n_rate = time.monotonic(), 0
        while not self._stop.is_set():
            try:
                block = self.client.read(0.1)
            except StationError as exc:
                self.lost = exc.message
                return
            n_rate += self._ingest(block)
            now = time.monotonic()
            if now - t_rate >= 1.0:
                self.rate_sps = n_rate / (now - t_rate)
                t_rate, n_rate = now, 0

    def _ingest(self, block) -> int:
        rows = self.processor.process(block).rows
        if len(rows):
            cols = [rows[k].astype(float) for k in MONITOR_COLUMNS]
            with self._lock:
                self._ring.extend(zip(*cols))
                self._received += len(rows)
        return len(rows)

    @property
    def received(self) -> int:
        """Rows received so far: a mark for :meth:`window` (``since``)."""
        return self._received

    def window(self, n_samples: int, timeout_s: float, since: int | None = None) -> np.ndarray:
        """``n_samples`` rows as an (n, 7) array of MONITOR_COLUMNS: the first ones received
        after the mark ``since`` (still in memory), else the next ones to arrive."""
        deadline = time.monotonic() + timeout_s
        start = self._received if since is None else since
        while self._received - start < n_samples and time.monotonic() < deadline:
            if self.lost:
                raise TransportError(f"the rig stopped answering: {self.lost}")
            time.sleep(0.02)
        with self._lock:
            rows = list(self._ring)
            held = min(len(rows), self._received - start)  # rows received since the mark
            rows = rows[len(rows) - held:][:n_samples] if held > 0 else rows[-n_samples:]
        if len(rows) < 10:
            raise DeviceError("no samples are arriving from the rig; check the cable, then reconnect")
        return np.array(rows, dtype=float)

    def last(self) -> tuple | None:
        """The newest row (MONITOR_COLUMNS), or None before the first sample."""
        with self._lock:
            return self._ring[-1] if self._ring else None

    def trace(self) -> Trace:
        with self._lock:
            rows = list(self._ring)
        if not rows:
            return Trace()
        arr = np.array(rows, dtype=float)
        return Trace(
            disp_mm=arr[:, 1], force_n=arr[:, 0], direction=arr[:, 2].astype("i1"),
            cycles=self.processor.segmenter.cycles, state=int(arr[-1, 2]),
        )
