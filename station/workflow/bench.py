"""The bench: one rig connection, its live readouts, tare, calibration and recording.

:class:`Bench` is the resource the app owns (and the headless demo drives): it connects to a
rig (a real one on USB, or the virtual rig on a pty), keeps a monitor thread reading the
stream while nothing is recorded (for readouts, tare and calibration), and hands the stream to
an :class:`~station.acquire.acquisition.Acquisition` while a run is recorded. Every method
may block (serial I/O); the app calls them from thread workers. Snapshots (:meth:`readout`,
:meth:`trace`) never block and are safe from any thread.
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from station.errors import StationError, TransportError
from station.workflow.readings import Readout, RecordResult, Trace

TARE_WINDOW_S = 0.4
#: after a mount, readings this recent (s) may still predate it (one read of the stream)
MOUNT_SETTLE_S = 0.35
CAPTURE_WINDOW_S = 0.5
#: standard gravity (m/s²): a known mass in grams weighs mass / 1000 × g newtons
STANDARD_GRAVITY = 9.80665


class Bench:
    """One rig connection. ``virtual`` (a :class:`station.workflow.virtual.VirtualBench`)
    makes it the demo bench: it starts the virtual rig and mounts each cut on it."""

    def __init__(
        self,
        runs_dir: str | Path,
        *,
        port: str | None = None,
        virtual: Any = None,
        config: Any = None,
        operator: str = "",
        rate_sps: int = 250,
        port_lister: Callable[[], list] | None = None,
        reconnect_timeout_s: float = 15.0,
    ) -> None:
        """``port_lister`` returns the machine's serial ports (default: pyserial's list, as
        :func:`station.acquire.discovery.list_ports` gives it)."""
        self.runs_dir = Path(runs_dir)
        self._port_lister = port_lister
        self.reconnect_timeout_s = reconnect_timeout_s
        """How long a recording waits for an unplugged rig to come back (same run)."""
        self.port = port
        self.virtual = virtual
        self.operator = operator
        self.rate_sps = rate_sps
        self._config = config
        self._lock = threading.RLock()
        self._client = None
        self._identity = None
        self._calibration = None
        self._monitor = None
        """The :class:`~station.workflow.monitor.Monitor` reading the rig while idle."""
        self._acq = None
        self._lost: str | None = None
        self._estimates: dict[str, Any] = {}
        self.mounted_label: str | None = None
        self.mounted_estimate = None
        self._abort = threading.Event()
        """Set by :meth:`close`: a recording in progress stops at once."""
        self._closing = False
        self._not_recording = threading.Event()
        """Clear while :meth:`record_run` owns the client (its acquisition thread and the
        checks after it): :meth:`close` waits for it before touching the client."""
        self._not_recording.set()
        self._last_trace: Trace | None = None
        """The last recording, shown until the next mount (review looks at it)."""
        self._mounted_mark: int | None = None
        """The monitor's sample count when the sample was mounted (where the tare looks)."""

    # -- connection ---------------------------------------------------------------------------
    @property
    def port_label(self) -> str:
        if self.virtual is not None:
            return "virtual rig (demo)"
        return self.port or "no port"

    @property
    def lost_reason(self) -> str | None:
        """Why the connection was lost (None while connected or never connected)."""
        return self._lost if self._client is not None else None

    @property
    def connected(self) -> bool:
        return self._client is not None and self._lost is None

    def ports(self) -> list[tuple[str, str]]:
        """(device, description) of the serial ports on this machine."""
        if self._port_lister is None:
            from station.acquire.discovery import list_ports

            self._port_lister = list_ports
        ports = [(p.device, p.description) for p in self._port_lister()]
        if self.virtual is not None and self.port:
            ports.insert(0, (self.port, "virtual rig (demo)"))
        return ports

    def connect(self, port: str | None = None) -> str:
        """Open the rig (discovering it when ``port`` is None); returns its identity line."""
        from station.acquire.acquisition import configure_for_runs
        from station.acquire.client import RigClient
        from station.acquire.transport import open_transport

        self.disconnect()
        port = port or self.port
        if self.virtual is not None and (port is None or port == self.port):
            port = self.virtual.start()
        elif port is None:
            from station.acquire.discovery import discover_rig

            port = discover_rig()
        transport = open_transport(port)
        try:
            client = RigClient(transport)
            client.identify()
            # gain 2/3, channels 0-2, free running: what the calibrations assume, whatever an
            # earlier session left on the rig
            configure_for_runs(client, self.rate_sps)
            identity = client.identity
        except BaseException:
            transport.close()
            raise
        calibration = self._load_calibration()
        with self._lock:
            self.port = port
            self._calibration = calibration
            self._identity = identity
            self._lost = None
            self._client = client
        self._start_monitor()
        return self.identity_line()

    def disconnect(self) -> None:
        freed = self._stop_monitor()
        with self._lock:
            client, self._client = self._client, None
        if client is not None and freed:
            try:
                client.stop()
            except StationError:
                pass
            finally:
                client.close()

    def close(self) -> None:
        """Release everything: a recording in progress is stopped and its file closed (as
        "aborted", with every sample so far), then the rig connection, then the virtual rig.

        The client has one owner at a time: this waits until the recording (its acquisition
        thread, also one waiting for an unplugged rig) and the monitor thread have ended
        before it stops and closes the client. A thread still running after
        :data:`CLOSE_TIMEOUT_S` keeps the client; it is then dropped without being touched."""
        with self._lock:
            self._closing = True
        self._abort.set()
        recording_ended = self._not_recording.wait(CLOSE_TIMEOUT_S)
        try:
            if recording_ended:
                self.disconnect()
            else:
                with self._lock:
                    self._client = None
        finally:
            if self.virtual is not None:
                self.virtual.stop()

    def identity_line(self) -> str:
        ident = self._identity
        if ident is None:
            return "not connected"
        return f"{ident.firmware} {ident.firmware_version} on {ident.board}"

    def identity_text(self) -> str:
        ident = self._identity
        if ident is None:
            return "[b]Device[/b]: not connected"
        cfg = ident.config
        return (
            f"[b]Device[/b] on {self.port_label}\n"
            f"  {ident.firmware} {ident.firmware_version} (protocol {ident.protocol_version})\n"
            f"  board {ident.board} · {ident.adc} at {ident.adc_address}\n"
            f"  {cfg.rate_sps} SPS · gain {cfg.gain} · channels {cfg.channels}"
        )

    def calibration_text(self) -> str:
        cal = self._calibration
        if cal is None:
            return ""
        f, d = cal.force, cal.displacement
        return (
            f"Force: {getattr(f, 'sensor', '')} {getattr(f, 'method', '')} "
            f"({getattr(f, 'slope_n_per_v', 0):.3f} N/V)\n"
            f"Displacement: {getattr(d, 'sensor', '')} {getattr(d, 'method', '')}"
        )

    # -- monitor ------------------------------------------------------------------------------
    def _start_monitor(self) -> None:
        from station.workflow.monitor import Monitor

        self._monitor = Monitor(self._client, self._calibration)

    def _stop_monitor(self) -> bool:
        """Stop the monitor thread; True when the client is free (no monitor, or it ended)."""
        monitor, self._monitor = self._monitor, None
        if monitor is None:
            return True
        freed = monitor.stop()
        self._lost = self._lost or monitor.lost
        if not freed:
            self._lost = self._lost or "the rig monitor did not stop; reconnect the rig"
        return freed

    def _frames_per_s(self) -> float:
        """Samples per second of rig time, as measured (the supply channel is decimated, so
        fewer than the ADC rate), or a guess before the first measurement."""
        monitor = self._monitor
        scale = getattr(self.virtual, "time_scale", 1.0) if self.virtual is not None else 1.0
        if monitor is not None and monitor.rate_sps > 0:
            return monitor.rate_sps / scale
        return self.rate_sps / 2

    def _window(self, seconds: float, since: int | None = None) -> np.ndarray:
        """``seconds`` of monitored samples (rig time) as an (n, 7) array: the next ones, or
        the first ones after the mark ``since``."""
        monitor = self._monitor
        if not self.connected or monitor is None:
            raise TransportError("the rig is not connected; connect it on the Rig screen (1)")
        scale = getattr(self.virtual, "time_scale", 1.0) if self.virtual is not None else 1.0
        n_wanted = max(10, int(seconds * self._frames_per_s()))
        return monitor.window(n_wanted, seconds / scale + 2.0, since=since)

    # -- snapshots ----------------------------------------------------------------------------
    def readout(self) -> Readout:
        if self._client is None or self._calibration is None:
            return Readout()
        monitor = self._monitor
        last = monitor.last() if monitor is not None else None
        stats = self._wire_stats()
        if last is None:
            return Readout(connected=self.connected, tare_n=self._calibration.tare_n, **stats)
        return Readout(
            connected=self.connected,
            force_n=float(last[0]),
            disp_mm=float(last[1]),
            tare_n=self._calibration.tare_n,
            raw_force=int(last[3]),
            raw_wiper=int(last[4]),
            raw_supply=int(last[5]),
            rate_sps=monitor.rate_sps if monitor is not None else 0.0,
            **stats,
        )

    def _wire_stats(self) -> dict[str, int]:
        """Frames and corrupt frames of the connection; missing samples and resets of the
        stream being read (the recording's while recording, else the monitor's)."""
        client = self._client
        if client is None:
            return {}
        dec = client.stats
        acq, monitor = self._acq, self._monitor
        proc = acq.processor if acq is not None else (monitor.processor if monitor else None)
        seq = proc.tracker.stats if proc is not None else None
        return {
            "frames": dec.frames,
            "corrupt": dec.corrupt,
            "missing": seq.missing if seq else 0,
            "resets": seq.resets if seq else 0,
        }

    def trace(self) -> Trace:
        """The live curve: the run being recorded, else the monitored last seconds."""
        acq = self._acq
        if acq is not None:
            return self._acq_trace(acq)
        if self._last_trace is not None:
            return self._last_trace
        monitor = self._monitor
        return monitor.trace() if monitor is not None else Trace()

    # -- tare and calibration -----------------------------------------------------------------
    def tare(self) -> float:
        """Zero the force from a quiet window; CalibrationError if the signal is not quiet."""
        from station.acquire.calibration import tare

        # The quiet moment is the one right after the sample was mounted (the technician's
        # Enter); later the hand may already be pressing.
        since, self._mounted_mark = self._mounted_mark, None
        if since is not None:
            # skip what was already on its way when the sample was mounted
            since += int(MOUNT_SETTLE_S * self._frames_per_s())
        window = self._window(TARE_WINDOW_S, since=since)
        untared = window[:, 0] + self._calibration.tare_n
        result = tare(untared)
        self._set_calibration(self._calibration.with_tare(result.offset_n))
        return result.offset_n

    def _set_calibration(self, calibration) -> None:
        self._calibration = calibration
        if self._monitor is not None:
            self._monitor.set_calibration(calibration)

    def capture(self, kind: str, nominal: float | None = None) -> np.ndarray:
        """A quiet window of raw readings for a calibration point (force: A0; disp: A1, A2).

        ``nominal`` is the point's known value (grams on the force sensor, or the stop's
        position in mm); on the virtual rig the station itself puts the mass on or moves the
        slider there."""
        if self.virtual is not None:
            if kind == "force":
                self.virtual.pose(force_n=(nominal or 0.0) / 1000.0 * STANDARD_GRAVITY)
            else:
                self.virtual.pose(disp_mm=nominal or 0.0)
            self._last_trace = None
            self.mounted_label = "calibration"
            self.mounted_estimate = None
            self._window(0.2)  # let the readings that predate the new pose go by
        window = self._window(CAPTURE_WINDOW_S)
        if kind == "force":
            return window[:, 3]
        return window[:, 4:6]

    def calibrate(self, kind: str, points: list[tuple[np.ndarray, float | None]]) -> str:
        """Compute and store a two-point calibration; returns a one-line summary."""
        from station.acquire import calibration as cal
        from station.acquire.config import StationConfig

        config = self._config or StationConfig.load()
        if kind == "force":
            (zero, _), (loaded, mass_g) = points
            new = cal.two_point_force(zero, loaded, mass_g / 1000.0)
            config = config.with_force(new)
            summary = f"Force: {new.slope_n_per_v:.3f} N/V with {mass_g:g} g"
            self._set_calibration(replace(self._calibration, force=new))
        else:
            (a, mm_a), (b, mm_b) = points
            new = cal.two_point_displacement(
                cal.pot_ratio(a[:, 0], a[:, 1]), mm_a, cal.pot_ratio(b[:, 0], b[:, 1]), mm_b
            )
            config = config.with_displacement(new)
            summary = f"Displacement: {new.slope_mm:.2f} mm per unit ratio ({mm_a:g}/{mm_b:g} mm)"
            self._set_calibration(replace(self._calibration, displacement=new))
        path = config.save()
        self._config = config
        return f"{summary}; saved in {path}"

    def _load_calibration(self):
        from station.acquire.config import StationConfig

        if self._config is None:
            self._config = StationConfig.load()
        base = self._config.calibration()
        if self.virtual is not None:
            base = self.virtual.calibration(base)
        return base

    # -- mounting -----------------------------------------------------------------------------
    def estimate(self, plan, spec):
        """The estimate of a profile as designed (cached; estimates are pure)."""
        from station.workflow.analysis import cached_estimate

        if spec.label not in self._estimates:
            self._estimates[spec.label] = cached_estimate(spec.build(plan.base_dir))
        self.mounted_estimate = self._estimates[spec.label]
        return self.mounted_estimate

    def mount(self, plan, spec, cut: int) -> None:
        """The sample is on the rig. On the virtual rig this swaps in that cut's physics."""
        if self.virtual is not None:
            self.virtual.mount_mechanism(spec.build(plan.base_dir), spec.label, cut, plan.cycles)
        self._mark_mount()
        self._last_trace = None
        self.mounted_label = f"{spec.label} ({spec.name}) cut {cut}"
        self.mounted_estimate = self._estimates.get(spec.label)

    def mount_spring(self, variant, sample: int) -> None:
        if self.virtual is not None:
            self.virtual.mount_spring(variant, sample)
        self._mark_mount()
        self._last_trace = None
        self.mounted_label = f"{variant.label}, sample {sample}"
        self.mounted_estimate = None

    def _mark_mount(self) -> None:
        monitor = self._monitor
        self._mounted_mark = monitor.received if monitor is not None else None

    # -- recording ----------------------------------------------------------------------------
    def record(self, runner, step, stop: threading.Event) -> RecordResult:
        """Record the runner's current cut: ``plan.cycles`` cycles, into the batch folder."""
        plan = runner.plan
        spec = plan.profiles[step.index]
        return self.record_run(
            batch=plan.name,
            sample=runner.sample_id(step),
            cut=step.cut,
            cycles=plan.cycles,
            stop=stop,
            mechanism=spec.build(plan.base_dir),
            operator=plan.operator or self.operator,
        )

    def record_run(
        self,
        *,
        batch: str,
        sample: str,
        cut: int,
        stop: threading.Event,
        cycles: int = 3,
        mechanism: Any = None,
        rig: str = "mechanism",
        spring: dict | None = None,
        operator: str = "",
        timeout_s: float | None = None,
    ) -> RecordResult:
        """Record one run with :class:`station.acquire.acquisition.Acquisition` until
        ``cycles`` press/release cycles are done, ``stop`` is set, or the rig is gone for
        good (a rig that comes back within ``reconnect_timeout_s`` continues the same run).
        The run file keeps every sample that arrived, with its status and reason."""
        with self._lock:
            if self._closing:
                raise TransportError("the station is closing")
            self._not_recording.clear()
        try:
            return self._record_run(batch=batch, sample=sample, cut=cut, stop=stop, cycles=cycles,
                                    mechanism=mechanism, rig=rig, spring=spring, operator=operator,
                                    timeout_s=timeout_s)
        finally:
            self._not_recording.set()

    def _record_run(self, *, batch, sample, cut, stop, cycles, mechanism, rig, spring, operator,
                    timeout_s) -> RecordResult:
        from station.acquire.acquisition import AcquisitionSettings, start_run

        if self._client is None:
            raise TransportError("the rig is not connected; connect it on the Rig screen (1)")
        if self._lost:
            raise TransportError(
                f"the rig connection was lost ({self._lost}); reconnect it on the Rig screen (1)"
            )
        if not self._stop_monitor():
            raise TransportError(f"{self._lost} on the Rig screen (1)")
        settings = AcquisitionSettings(
            cycles=cycles, reconnect_timeout_s=self.reconnect_timeout_s, history=DISPLAY_ROWS
        )
        acq = start_run(
            self._client, self.runs_dir, sample=sample, calibration=self._calibration,
            settings=settings, batch=batch, cut=cut, operator=operator or self.operator,
            mechanism=mechanism, rig=rig, spring=spring, on_rows=self._on_first_rows(),
        )
        self._acq = acq
        deadline = time.monotonic() + (timeout_s or RECORD_TIMEOUT_S)
        try:
            while acq.wait(0.1) is None:
                if stop.is_set():
                    acq.abort(f"stopped by the operator after {acq.snapshot().cycles} cycles")
                elif self._abort.is_set():
                    acq.abort(f"the station was closed after {acq.snapshot().cycles} cycles")
                elif time.monotonic() > deadline:
                    acq.abort(f"{cycles} cycles were not done within {timeout_s or RECORD_TIMEOUT_S:g} s")
            result = acq.result
        finally:
            self._last_trace = self._acq_trace(acq)
            self._acq = None
            if self.virtual is not None:
                self.virtual.let_go()  # the hand presses until the recording stops
        with self._lock:
            closing = self._closing
        if result.status != "ok" and not closing and not self._answers():
            self._lost = result.reason
        with self._lock:
            if self._lost is None and not self._closing:
                self._start_monitor()
        return RecordResult(result.path, result.status, result.reason, result.n_samples, result.cycles)

    def _on_first_rows(self) -> Callable[[Any], None] | None:
        """On the virtual rig: start the hand when the recording stores its first rows."""
        virtual = self.virtual
        if virtual is None:
            return None
        started = threading.Event()

        def on_rows(rows) -> None:
            if not started.is_set():
                started.set()
                virtual.start_hand()

        return on_rows

    @property
    def recording(self) -> bool:
        """A run is being recorded now (quitting would cut it short)."""
        return self._acq is not None

    def recording_state(self) -> tuple[str, str]:
        """(state, message) of the recording in progress ("reconnecting", ...), else ("", "")."""
        acq = self._acq
        if acq is None:
            return "", ""
        snap = acq.snapshot()
        return snap.state, snap.message

    def _answers(self) -> bool:
        """Does the rig still answer after a run that did not end well?"""
        try:
            self._client.ping()
        except StationError:
            return False
        return True

    @staticmethod
    def _acq_trace(acq) -> Trace:
        snap = acq.snapshot()
        return Trace(
            disp_mm=snap.disp_mm_history, force_n=snap.force_n_history,
            direction=snap.direction_history, cycles=snap.cycles, state=int(snap.direction),
        )


#: how long :meth:`Bench.close` waits for a recording to end (its acquisition thread stops
#: within a read or a reconnect poll; this bounds a starved machine, not a normal close)
CLOSE_TIMEOUT_S = 30.0
#: a recording that never completes its cycles stops after this long (s)
RECORD_TIMEOUT_S = 600.0
#: samples of a recording kept for the live display (the file keeps them all)
DISPLAY_ROWS = 20000
