"""The acquisition thread: read the rig, store every valid sample, segment strokes.

:class:`Acquisition` owns the read loop of one run. It reads blocks from a
:class:`~station.acquire.client.RigClient`, turns them into rows (:class:`SampleProcessor`),
appends them to the :class:`~station.storage.writer.RunWriter` (which hands them to the OS
every 20 ms), and keeps a small thread-safe :class:`Snapshot` for displays. A display may skip
snapshots; storage never skips a sample.

It survives a disconnect: the client reconnects to the same port, streaming resumes in the
same run, and the gap is recorded as ``disconnect``/``reconnect`` events. It stops at
``cycles`` complete press-release cycles, after ``duration_s`` of run time, on :meth:`stop`,
or on a failure, whose reason becomes the run's ``status_reason``.

Typical use (what ``station acquire`` does)::

    acq = start_run(client, runs_dir, sample="C", cut=2, calibration=cal, settings=...)
    result = acq.wait()
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from station.acquire.calibration import Calibration, Tare, tare
from station.firmware import protocol as wire
from station.acquire.pipeline import SampleProcessor
from station.acquire.segment import RELEASE, SegmentParams
from station.errors import (CalibrationError, DeviceError, DisconnectedError, RigTimeoutError,
                            StationError, StorageError)

#: Snapshot states, in the order a run goes through them.
STATES = ("starting", "running", "reconnecting", "stopping", "done")


@dataclass(frozen=True)
class AcquisitionSettings:
    """How a run is acquired and when it stops."""

    rate_sps: int | None = None
    #: Stop after this many complete press + release cycles.
    cycles: int | None = None
    #: Stop after this much run time (s, device clock).
    duration_s: float | None = None
    segment: SegmentParams = field(default_factory=SegmentParams)
    read_timeout_s: float = 0.05
    reconnect_timeout_s: float = 15.0
    #: No sample for this long (s, host clock; at least 3 frame periods) while streaming:
    #: ask the rig for its status, restart its stream if it stopped, and fail the run if it
    #: stays mute for ``reconnect_timeout_s``.
    silence_timeout_s: float = 5.0
    #: Points kept for the live display (the last N samples).
    history: int = 4000


@dataclass(frozen=True)
class Snapshot:
    """What a display needs, copied under a lock; cheap to take at any rate."""

    state: str
    n_samples: int
    time_s: float
    force_n: float
    disp_mm: float
    direction: int
    stroke: int
    cycles: int
    rate_sps: float
    wire: Mapping[str, int]
    #: The last ``settings.history`` samples, oldest first.
    disp_mm_history: np.ndarray
    force_n_history: np.ndarray
    direction_history: np.ndarray
    message: str = ""


@dataclass(frozen=True)
class AcquisitionResult:
    path: Path
    status: str
    reason: str
    n_samples: int
    cycles: int
    duration_s: float
    wire: Mapping[str, int]


class Acquisition:
    """One run's read loop in its own thread: ``start()``, ``stop()``, ``wait()``, ``snapshot()``.

    ``on_rows`` (optional) is called from the acquisition thread with each stored block of
    rows (:data:`~station.storage.layout.ROW_DTYPE`); keep it quick. Its exceptions are
    ignored: a display must never stop storage.
    """

    def __init__(
        self,
        client: Any,
        writer: Any,
        calibration: Calibration,
        *,
        settings: AcquisitionSettings = AcquisitionSettings(),
        on_rows: Callable[[np.ndarray], None] | None = None,
    ) -> None:
        self.client = client
        self.writer = writer
        self.calibration = calibration
        self.settings = settings
        self.on_rows = on_rows
        self.processor = SampleProcessor(calibration, settings.segment)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._stop_status = "ok"
        self._stop_reason = ""
        self._thread: threading.Thread | None = None
        self._result: AcquisitionResult | None = None
        self._state = "starting"
        self._message = ""
        self._reconnects = 0
        self._t0 = 0.0
        n = max(1, settings.history)
        self._hist_d = np.full(n, np.nan)
        self._hist_f = np.full(n, np.nan)
        self._hist_dir = np.zeros(n, dtype="i1")
        self._hist_n = 0
        self._last = (np.nan, np.nan, 0)

    # -- control ----------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        return self.writer.path

    def start(self) -> "Acquisition":
        """Start the acquisition thread (streaming starts there)."""
        if self._thread is not None:
            raise RuntimeError("this acquisition was already started")
        self._thread = threading.Thread(target=self._run_safely, name="acquisition", daemon=True)
        self._thread.start()
        return self

    def stop(self, reason: str = "stopped by the operator", *, status: str = "ok") -> None:
        """Ask the run to end (status ``ok``, or ``aborted`` to discard it as a retake)."""
        if not self._stop.is_set():
            self._stop_status, self._stop_reason = status, reason
            self._stop.set()

    def abort(self, reason: str = "aborted by the operator") -> None:
        self.stop(reason, status="aborted")

    def wait(self, timeout: float | None = None) -> AcquisitionResult | None:
        """Wait for the run to end; the result, or None if ``timeout`` passed first."""
        if self._thread is None:
            raise RuntimeError("start() the acquisition first")
        self._thread.join(timeout)
        return self._result

    def run(self) -> AcquisitionResult:
        """Run in the calling thread until a stop condition; returns the result."""
        self._run_safely()
        assert self._result is not None
        return self._result

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    @property
    def result(self) -> AcquisitionResult | None:
        return self._result

    def snapshot(self) -> Snapshot:
        """The current state for a display (thread-safe, copies)."""
        with self._lock:
            n = self._hist_n
            size = len(self._hist_d)
            if n < size:
                sl = slice(0, n)
                d, f, r = self._hist_d[sl].copy(), self._hist_f[sl].copy(), self._hist_dir[sl].copy()
            else:
                k = n % size
                d = np.concatenate((self._hist_d[k:], self._hist_d[:k]))
                f = np.concatenate((self._hist_f[k:], self._hist_f[:k]))
                r = np.concatenate((self._hist_dir[k:], self._hist_dir[:k]))
            last_d, last_f, last_dir = self._last
            elapsed = time.monotonic() - self._t0 if self._t0 else 0.0
            seg = self.processor.segmenter
            return Snapshot(
                state=self._state, n_samples=self.processor.stored,
                time_s=self.processor.last_time_s, force_n=last_f, disp_mm=last_d,
                direction=last_dir, stroke=seg.stroke, cycles=seg.cycles,
                rate_sps=self.processor.stored / elapsed if elapsed > 0 else 0.0,
                wire=self._wire(), disp_mm_history=d, force_n_history=f, direction_history=r,
                message=self._message,
            )

    # -- the loop ---------------------------------------------------------------------------

    def _run_safely(self) -> None:
        status, reason = "failed", "the acquisition stopped unexpectedly"
        try:
            status, reason = self._loop()
        except StorageError as exc:
            status, reason = "failed", f"storage: {exc}"
        except StationError as exc:
            status, reason = "failed", str(exc)
        except Exception as exc:  # noqa: BLE001 - the run must still be closed with a reason
            status, reason = "failed", f"internal error: {type(exc).__name__}: {exc}"
        finally:
            self._finish(status, reason)

    def _loop(self) -> tuple[str, str]:
        client, settings = self.client, self.settings
        _drain(client)
        client.start()
        self.processor.new_stream()
        self._t0 = time.monotonic()
        self._set_state("running")
        last_data = last_check = time.monotonic()
        while not self._stop.is_set():
            try:
                decoded = client.read(settings.read_timeout_s)
                now = time.monotonic()
                limit = self._silence_limit_s()
                if len(decoded.samples):
                    last_data = now
                elif now - last_data > limit and now - last_check > limit:
                    if self._wake_silent_rig(now - last_data):
                        last_data = time.monotonic()  # restarted: give it a fresh chance
                    elif now - last_data > limit + settings.reconnect_timeout_s:
                        raise DeviceError(
                            f"the rig says it is streaming, but no sample arrived for "
                            f"{now - last_data:.0f} s: the link loses every frame")
                    last_check = time.monotonic()
            except DisconnectedError as exc:
                self._reconnect(exc)
                last_data = last_check = time.monotonic()
                continue
            self._store(self.processor.process(decoded))
            self.writer.update_wire(self._wire())
            self.writer.flush_if_due()
            done = self._stop_condition()
            if done:
                return "ok", done
        return self._stop_status, self._stop_reason

    def _store(self, out) -> None:
        for ev in out.events:
            self.writer.add_event(ev.kind, ev.detail, time_s=ev.time_s, seq=ev.seq)
        if len(out.rows):
            self.writer.append(out.rows)
            self._remember(out.rows)

    def _stop_condition(self) -> str:
        s, seg = self.settings, self.processor.segmenter
        if s.cycles and seg.cycles >= s.cycles and seg.direction != RELEASE:
            return f"{seg.cycles} cycles done"
        if s.duration_s and self.processor.last_time_s >= s.duration_s:
            return f"duration {s.duration_s:g} s reached"
        return ""

    def _reconnect(self, exc: DisconnectedError) -> None:
        lost_at = time.monotonic()
        self._set_state("reconnecting", str(exc))
        self.writer.add_event("disconnect", str(exc)[:240], time_s=self.processor.last_time_s,
                              seq=self.processor.last_seq)
        self.writer.flush()
        try:
            self.client.reconnect(timeout_s=self.settings.reconnect_timeout_s, stop=self._stop)
        except StationError as exc2:
            if self._stop.is_set():
                return  # stopped while waiting: the loop ends with the stop's status and reason
            raise DisconnectedError(f"the rig disconnected and did not come back: {exc2}") from exc2
        gap_s = time.monotonic() - lost_at
        self._reconnects += 1
        self.processor.new_stream(gap_s=gap_s)
        self.writer.add_event("reconnect", f"streaming again after {gap_s:.2f} s without the rig",
                              time_s=self.processor.last_time_s, seq=self.processor.last_seq)
        self._set_state("running", f"reconnected after {gap_s:.1f} s")

    def _silence_limit_s(self) -> float:
        identity = getattr(self.client, "identity", None)
        period_s = identity.config.period_ms / 1000.0 if identity is not None else 0.0
        return max(self.settings.silence_timeout_s, 3.0 * period_s)

    def _wake_silent_rig(self, silent_s: float) -> bool:
        """Streaming, port still open, but no samples: a hung link or a rig that stopped.
        True if the rig had stopped streaming and was started again."""
        self._set_state("reconnecting", f"no samples for {silent_s:.1f} s")
        self.writer.add_event("stall", f"no samples for {silent_s:.1f} s; asking the rig",
                              time_s=self.processor.last_time_s, seq=self.processor.last_seq)
        self.writer.flush()
        deadline = time.monotonic() + self.settings.reconnect_timeout_s
        while True:
            try:
                status = self.client.status()
                break
            except RigTimeoutError as exc:
                if time.monotonic() >= deadline or self._stop.is_set():
                    raise DeviceError(
                        f"the rig sent no samples for {silent_s + self.settings.reconnect_timeout_s:.0f} s "
                        f"and stopped answering ({exc})") from exc
        self._set_state("running")
        if status.streaming:
            return False
        self.client.start()
        self.processor.new_stream()
        self.writer.add_event("restart", "the rig had stopped streaming; started again",
                              time_s=self.processor.last_time_s, seq=self.processor.last_seq)
        return True

    def _finish(self, status: str, reason: str) -> None:
        self._set_state("stopping")
        final = None
        try:
            sent = self.client.stop()
            # Samples that arrived between our last read and the stop reply are valid: store them.
            final = self.processor.process(self.client.read(0.0))
            self.processor.tracker.finish(sent)  # samples lost at the very end count too
        except Exception:  # noqa: BLE001 - the rig may be gone; the run is closed regardless
            pass
        cycles = self.processor.segmenter.cycles
        try:
            if final is not None:
                self._store(final)
            self.writer.update_wire(self._wire())
            self.writer.add_event("stop", reason[:240], time_s=self.processor.last_time_s,
                                  seq=self.processor.last_seq)
        except StationError as exc:
            # A storage failure is never an ``ok`` run; the writer also forces ``failed``.
            status, reason = "failed", f"storage: {exc}; {reason}" if reason else f"storage: {exc}"
        self.writer.close(status, reason, cycles=cycles)
        # What the file says, not what was asked: the writer turns a failed store into "failed".
        status, reason = self.writer.status, self.writer.status_reason
        with self._lock:
            self._result = AcquisitionResult(
                path=self.writer.path, status=status, reason=reason,
                n_samples=self.writer.n_samples, cycles=cycles,
                duration_s=self.processor.last_time_s, wire=self._wire(),
            )
            self._state = "done"
            self._message = reason

    # -- helpers ----------------------------------------------------------------------------

    def _wire(self) -> dict[str, int]:
        dec = self.client.stats
        seq = self.processor.tracker.stats
        return {
            "frames": int(dec.frames), "corrupt": int(dec.corrupt),
            "garbage_bytes": int(dec.garbage_bytes), "missing": int(seq.missing),
            "gaps": int(seq.gaps), "resets": int(seq.resets), "reconnects": self._reconnects,
        }

    def _set_state(self, state: str, message: str = "") -> None:
        with self._lock:
            self._state, self._message = state, message

    def _remember(self, rows: np.ndarray) -> None:
        with self._lock:
            size = len(self._hist_d)
            tail = rows[-size:]
            idx = (self._hist_n + np.arange(len(tail))) % size
            self._hist_d[idx] = tail["disp_mm"]
            self._hist_f[idx] = tail["force_n"]
            self._hist_dir[idx] = tail["direction"]
            self._hist_n += len(tail)
            last = rows[-1]
            self._last = (float(last["disp_mm"]), float(last["force_n"]), int(last["direction"]))
        if self.on_rows is not None:
            try:
                self.on_rows(rows)
            except Exception:  # noqa: BLE001 - display problems never stop storage
                pass


def configure_for_runs(client: Any, rate_sps: int | None = None) -> Any:
    """Put the rig's ADC in the configuration the station's calibrations assume (gain 2/3,
    channels 0-2, free-running frames), whatever an earlier session left it in, at
    ``rate_sps`` (None: keep the rig's rate); ``client.identity`` is updated. Returns the new
    AdcConfig."""
    config = client.configure(rate_sps=rate_sps, gain="2/3", channels="012", period_ms=0)
    identity = getattr(client, "identity", None)
    if identity is not None and hasattr(identity, "config"):
        client.identity = replace(identity, config=config)
    return config


def _drain(client: Any) -> None:
    """Discard samples of an earlier stream still buffered (they precede our ``start``)."""
    client.read(0.0)


def read_window(client: Any, seconds: float) -> np.ndarray:
    """Stream for ``seconds`` and return the raw samples (SAMPLE_DTYPE); for tare and calibration."""
    client.start()
    parts = []
    deadline = time.monotonic() + seconds
    try:
        while time.monotonic() < deadline:
            block = client.read(min(0.05, max(0.0, deadline - time.monotonic())))
            if len(block.samples):
                parts.append(block.samples)
    finally:
        client.stop()
        _drain(client)
    if not parts:
        from station.errors import RigTimeoutError

        raise RigTimeoutError(f"no samples from the rig in {seconds:g} s")
    return np.concatenate(parts)


def measure_tare(client: Any, calibration: Calibration, *, window_s: float = 0.5,
                 max_sd_n: float = 0.02, max_span_n: float = 0.1,
                 wait_s: float = 0.0) -> tuple[Calibration, Tare]:
    """Tare from a quiet window read now (not part of any run): the calibration with its
    ``tare_n`` set, and the :class:`Tare`. :class:`CalibrationError` when not quiet.

    ``wait_s`` > 0: keep streaming up to that much longer for the first quiet ``window_s``
    (device clock) — the slider coming to rest — before refusing.
    """
    if wait_s <= 0:
        samples = read_window(client, window_s)
        result = tare(calibration.force.force_n(samples["a0"]), max_sd_n=max_sd_n, max_span_n=max_span_n)
        return calibration.with_tare(result.offset_n), result
    window_ms = window_s * 1000.0
    client.start()
    parts: list[np.ndarray] = []
    problem: StationError | None = None
    deadline = time.monotonic() + window_s + wait_s
    try:
        while time.monotonic() < deadline:
            block = client.read(0.05)
            if not len(block.samples):
                continue
            parts.append(block.samples)
            samples = np.concatenate(parts)
            age_ms = (int(samples["ticks_ms"][-1]) - samples["ticks_ms"].astype(np.int64)) % wire.TICKS_MODULUS
            recent = samples[age_ms <= window_ms]
            if age_ms[0] < window_ms:
                continue  # not a whole window yet
            parts = [recent]
            try:
                result = tare(calibration.force.force_n(recent["a0"]), max_sd_n=max_sd_n,
                              max_span_n=max_span_n)
            except StationError as exc:
                problem = exc
                continue
            return calibration.with_tare(result.offset_n), result
    finally:
        client.stop()
        _drain(client)
    if problem is None:
        raise RigTimeoutError(f"no {window_s:g} s of samples from the rig within {window_s + wait_s:g} s")
    raise CalibrationError(f"{problem} (waited {wait_s:g} s for the force to settle)") from problem


def start_run(
    client: Any,
    runs_dir: str | Path,
    *,
    sample: str,
    calibration: Calibration,
    settings: AcquisitionSettings = AcquisitionSettings(),
    batch: str = "default",
    cut: int = 1,
    operator: str = "",
    mechanism: Any = None,
    rig: str = "mechanism",
    spring: Mapping[str, Any] | None = None,
    profile: Any = None,
    tare_info: Tare | None = None,
    on_rows: Callable[[np.ndarray], None] | None = None,
    **writer_kwargs: Any,
) -> Acquisition:
    """Create the run file (with the rig's identity and the calibration) and start acquiring."""
    from station.storage.provenance import read_virtual_note
    from station.storage.writer import RunWriter

    configure_for_runs(client, settings.rate_sps)
    identity = getattr(client, "identity", None)
    firmware = identity.to_json_dict() if identity is not None and hasattr(identity, "to_json_dict") else None
    extra: dict[str, Any] = {"settings": {"rate_sps": settings.rate_sps, "cycles": settings.cycles,
                                          "duration_s": settings.duration_s,
                                          "hysteresis_mm": settings.segment.hysteresis_mm,
                                          "rest_s": settings.segment.rest_s,
                                          "start_tolerance_mm": settings.segment.start_tolerance_mm}}
    if tare_info is not None:
        extra["tare"] = tare_info.__dict__
    port = getattr(getattr(client, "transport", None), "name", None)
    virtual = read_virtual_note(port)
    if virtual is not None:
        extra["virtual_rig"] = virtual
    writer = RunWriter.create(
        runs_dir, sample=sample, batch=batch, cut=cut, operator=operator, mechanism=mechanism,
        rig=rig, spring=spring, calibration=calibration, firmware=firmware,
        source=f"rig:{port or '?'}", profile=profile,
        extra=extra, **writer_kwargs,
    )
    return Acquisition(client, writer, calibration, settings=settings, on_rows=on_rows).start()


__all__ = ["Acquisition", "AcquisitionResult", "AcquisitionSettings", "Snapshot", "configure_for_runs", "measure_tare",
           "read_window", "start_run"]
