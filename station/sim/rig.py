"""The virtual rig: the real firmware, on host modules, on a pseudo-terminal.

:class:`VirtualRig` opens a pty, and in a thread of this process runs the very files that
``station firmware install`` copies to the board (``station/firmware/boot.py`` then
``code.py``) on the host versions of ``board``, ``busio``, ``usb_cdc``, ``supervisor``...
(:mod:`station.sim.hostmods`), the firmware's own register-level ADS1115 code talking to
the emulated chip of :mod:`station.sim.ads1115`. The chip samples the bench physics
(``source.pin_voltages(t_s)``, ``source.contact(t_s)``) on the rig's one clock, which is
also what ``supervisor.ticks_ms()`` and ``time.sleep`` use. ``time_scale`` > 1 runs that
clock faster than the wall clock (for demos and quick tests).

The device path it reports is a symlink pointing at the pty's slave (like
``/dev/serial/by-id/...``), in a private temporary folder or at ``link_path``: when a fault
disconnects the rig, the pty is closed and a new one appears later under the same path.
"""

from __future__ import annotations

import errno
import fcntl
import os
import random
import select
import shutil
import struct
import tempfile
import termios
import threading
import time
import tty
from collections import deque
from pathlib import Path
from typing import Any, Protocol

from station.errors import SimulationError
from station.sim import hostmods
from station.sim.ads1115 import ADS1115, I2CBus
from station.sim.faults import BANNER, FaultPlan, Ledger, WireFaults

FIRMWARE_DIR = hostmods.FIRMWARE_DIR
ADC_ADDRESS = 0x48


class BenchSource(Protocol):
    """What the rig needs from the bench physics (station.sim.physics provides it)."""

    def pin_voltages(self, t_s: float) -> tuple[float, float, float, float]: ...

    def contact(self, t_s: float) -> bool: ...


class RestingBench:
    """A bench at rest: no force (2.5 V), slider mid-travel, 5 V pot supply."""

    def __init__(self, force_v: float = 2.5, wiper_v: float = 2.5, supply_v: float = 5.0) -> None:
        self.volts = (force_v, wiper_v, supply_v, 0.0)

    def pin_voltages(self, t_s: float) -> tuple[float, float, float, float]:
        return self.volts  # type: ignore[return-value]

    def contact(self, t_s: float) -> bool:
        return False


class RigClock:
    """Seconds since the rig started, optionally running ``time_scale`` times faster."""

    def __init__(self, time_scale: float = 1.0) -> None:
        if time_scale <= 0:
            raise SimulationError(f"time scale must be positive, not {time_scale}")
        self.time_scale = time_scale
        self._origin = time.monotonic()

    def now_s(self) -> float:
        return (time.monotonic() - self._origin) * self.time_scale

    def wall_s(self, seconds: float) -> float:
        return seconds / self.time_scale


class _Halt(BaseException):
    """Unwinds the firmware thread when the rig stops (not catchable by `except Exception`)."""


class _Reset(BaseException):
    """Unwinds the firmware for a reset; ``disconnect`` also takes the pty away for a while."""

    def __init__(self, disconnect: bool = False) -> None:
        super().__init__("disconnect" if disconnect else "reset")
        self.disconnect = disconnect


class PtyLink:
    """The pty pair and the stable symlink the host opens."""

    def __init__(self, link_path: Path, ledger: Ledger | None = None) -> None:
        self.link_path = link_path
        self.master = -1
        self.slave = -1
        self.slave_path = ""
        self.overflow_bytes = 0
        self.ledger = ledger
        self._written = 0  # bytes written to this pty
        #: (end offset in the pty's byte stream, ledger index) of recent sample frames, so
        #: that those still unread when the pty closes are known (the pty holds < 64 KiB)
        self._recent: deque[tuple[int, int]] = deque(maxlen=8192)

    def open(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        self.master, self.slave = master, slave
        self._written = 0
        self._recent.clear()
        self.slave_path = os.ttyname(slave)
        tmp = self.link_path.with_name(self.link_path.name + ".new")
        try:
            if tmp.is_symlink() or tmp.exists():
                tmp.unlink()
            os.symlink(self.slave_path, tmp)
            os.replace(tmp, self.link_path)
        except OSError as exc:
            for fd in (master, slave):  # not close(): the link path is not ours to remove
                os.close(fd)
            self.master = self.slave = -1
            raise SimulationError(f"cannot create the link {self.link_path}: {exc.strerror or exc}") from exc

    def close(self) -> None:
        self._mark_unread()
        for fd in (self.master, self.slave):
            if fd >= 0:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self.master = self.slave = -1
        try:
            self.link_path.unlink()
        except FileNotFoundError:
            pass

    def _mark_unread(self) -> None:
        """Frames the host had not read when the pty closes are lost: say so in the ledger.
        (A host reading in the instant between this count and the close could make one
        frame look unread that it did get.)"""
        if self.ledger is None or self.slave < 0 or not self._recent:
            return
        try:
            pending = struct.unpack("i", fcntl.ioctl(self.slave, termios.FIONREAD, b"\0\0\0\0"))[0]
        except OSError:
            return
        read_up_to = self._written - pending
        self.ledger.lost_after_delivery([i for end, i in self._recent if end > read_up_to], "unread")

    @property
    def is_open(self) -> bool:
        return self.master >= 0

    def read_available(self) -> bytes:
        try:
            return os.read(self.master, 65536)
        except BlockingIOError:
            return b""
        except OSError as exc:
            if exc.errno == errno.EIO:  # no process has the slave open
                return b""
            raise

    def wait_readable(self, timeout_s: float) -> bool:
        if timeout_s <= 0:
            return False
        readable, _, _ = select.select([self.master], [], [], timeout_s)
        return bool(readable)

    def write(self, data: bytes, frames: list[tuple[int, int]] = (), give_up_s: float = 1.0) -> None:
        """Write everything, waiting while the host is slow; past ``give_up_s`` drop the rest
        (nobody is reading: on a board the USB stack would drop it too). ``frames``: (end
        offset in ``data``, ledger index) of the sample frames in it."""
        view = memoryview(data)
        deadline = time.monotonic() + give_up_s
        start = self._written
        while view:
            try:
                n = os.write(self.master, view)
                view = view[n:]
                self._written += n
                continue
            except BlockingIOError:
                pass
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self.overflow_bytes += len(view)
                if self.ledger is not None:
                    done = self._written - start
                    self.ledger.lost_after_delivery([i for end, i in frames if end > done], "overflow")
                frames = [(end, i) for end, i in frames if end <= done] if self.ledger else ()
                break
            select.select([], [self.master], [], min(remaining, 0.05))
        self._recent.extend((start + end, i) for end, i in frames)


class HostSerial:
    """``usb_cdc.data`` on the host: the CircuitPython ``usb_cdc.Serial`` API on the pty."""

    def __init__(self, machine: "Machine") -> None:
        self._machine = machine
        self._rx = bytearray()
        self.timeout = 1.0
        self.write_timeout = None

    def _fill(self) -> None:
        self._machine.checkpoint()
        self._rx += self._machine.link.read_available()

    @property
    def in_waiting(self) -> int:
        self._fill()
        return len(self._rx)

    @property
    def out_waiting(self) -> int:
        return 0

    @property
    def connected(self) -> bool:
        return self._machine.link_connected()

    def read(self, size: int = 1) -> bytes:
        self._fill()
        if len(self._rx) < size and self.timeout:
            deadline = self._machine.clock.now_s() + self.timeout
            while len(self._rx) < size:
                remaining = deadline - self._machine.clock.now_s()
                if remaining <= 0:
                    break
                self._machine.wait_input(remaining)
                self._fill()
        out = bytes(self._rx[:size])
        del self._rx[:size]
        return out

    def readinto(self, buf) -> int:
        data = self.read(len(buf))
        buf[: len(data)] = data
        return len(data)

    def readline(self, size: int = -1) -> bytes:
        self._fill()
        i = self._rx.find(b"\n")
        n = len(self._rx) if i < 0 else i + 1
        if size >= 0:
            n = min(n, size)
        out = bytes(self._rx[:n])
        del self._rx[:n]
        return out

    def write(self, buf) -> int:
        return self._machine.transmit(bytes(buf), self.write_timeout)

    def flush(self) -> None:
        return None

    def reset_input_buffer(self) -> None:
        self._fill()
        self._rx.clear()

    def reset_output_buffer(self) -> None:
        return None


class Machine:
    """One emulated Trinket M0 with its ADS1115, contact switch and USB link."""

    contact_pin_name = "D3"

    def __init__(
        self,
        source: BenchSource,
        *,
        clock: RigClock,
        link: PtyLink,
        faults: WireFaults,
        firmware_dir: Path = FIRMWARE_DIR,
        console_lines: int = 200,
    ) -> None:
        self.clock = clock
        self.link = link
        self.faults = faults
        self.firmware_dir = Path(firmware_dir)
        self.console: deque[str] = deque(maxlen=console_lines)
        self._source_lock = threading.Lock()
        self._source = source
        self._halt = threading.Event()
        self.i2c_pullups = not faults.plan.no_pullups
        self.bus = I2CBus()
        self.bus.fault = faults.i2c_hook if faults.plan.i2c else None
        # Each chip's oscillator is a little off (datasheet: +/-10 %); drawn from the seed.
        rate_error = faults.rng.uniform(-0.03, 0.03)
        self.chip = ADS1115(source, self, override=faults.adc_override, rate_error=rate_error)
        if not faults.plan.no_adc:
            self.bus.devices[ADC_ADDRESS] = self.chip
        self._boot_s = 0.0
        self._booting = False
        self._data_enabled = False
        self.serial: HostSerial | None = None
        self.boots = 0
        self.last_error: str | None = None

    # -- time ------------------------------------------------------------------------------
    def now_s(self) -> float:
        return self.clock.now_s()

    def ms_since_boot(self) -> int:
        return int((self.clock.now_s() - self._boot_s) * 1000.0)

    def sleep(self, seconds: float) -> None:
        self.checkpoint()
        if seconds > 0 and self._halt.wait(self.clock.wall_s(seconds)):
            raise _Halt()

    def wait_input(self, seconds: float) -> None:
        """Sleep until the host sends bytes or ``seconds`` of rig time pass."""
        if self._halt.is_set():
            raise _Halt()
        wall = min(self.clock.wall_s(seconds), 0.1)  # wake up for timed faults and stop
        if self.link.is_open:
            self.link.wait_readable(wall)
        elif self._halt.wait(wall):
            raise _Halt()

    # -- the bench ---------------------------------------------------------------------------
    @property
    def source(self) -> BenchSource:
        return self._source

    def mount(self, source: BenchSource) -> None:
        with self._source_lock:
            self._source = source
            self.chip.set_source(source)

    def contact_closed(self) -> bool:
        source = self._source
        contact = getattr(source, "contact", None)
        return bool(contact(self.clock.now_s())) if contact is not None else False

    # -- USB ---------------------------------------------------------------------------------
    def usb_enable(self, *, console: bool, data: bool) -> None:
        if not self._booting:
            raise RuntimeError("Cannot change USB devices now")  # as on the board, after boot.py
        self._data_enabled = data

    def link_connected(self) -> bool:
        return self.link.is_open

    def checkpoint(self) -> None:
        """Where the firmware touches the outside world: stop, and timed faults, act here."""
        if self._halt.is_set():
            raise _Halt()
        event = self.faults.due(self.clock.now_s())
        if event == "stall":
            self.sleep(self.faults.plan.stall_s)
        elif event == "reset":
            raise _Reset()
        elif event == "disconnect":
            raise _Reset(disconnect=True)

    def transmit(self, data: bytes, write_timeout_s: float | None = None) -> int:
        """``write_timeout_s``: the firmware's ``usb_cdc.data.write_timeout``. None (wait for
        ever, CircuitPython's default) is bounded at 5 s here so that the rig stays stoppable."""
        self.checkpoint()
        out, stall_s, frames = self.faults.transmit(data)
        if stall_s:
            self.sleep(stall_s)
        if out and self.link.is_open:
            give_up_s = 5.0 if write_timeout_s is None else write_timeout_s
            self.link.write(out, frames, give_up_s=give_up_s)
        elif frames:
            self.faults.ledger.lost_after_delivery([i for _, i in frames], "unread")
        return len(data)

    def request_reload(self) -> None:
        raise _Reset()

    # -- running -----------------------------------------------------------------------------
    def _print(self, *args: Any, sep: str = " ", end: str = "\n", **_: Any) -> None:
        self.console.append(sep.join(str(a) for a in args))

    def _boot(self) -> None:
        """Power-on: chip reset, ticks restart, boot.py, then code.py on a fresh module set."""
        self.boots += 1
        self.faults.ledger.boot()
        self.chip.power_on_reset()
        self._boot_s = self.clock.now_s()
        modules = hostmods.load_modules(self, self.firmware_dir)
        self._booting = True
        self._data_enabled = False
        try:
            boot_py = self.firmware_dir / "boot.py"
            if boot_py.exists():
                hostmods.run_firmware(boot_py, modules, self._print)
        finally:
            self._booting = False
        self.serial = HostSerial(self) if self._data_enabled else None
        modules["usb_cdc"].data = self.serial
        hostmods.run_firmware(self.firmware_dir / "code.py", modules, self._print)
        self._print("Code done running.")

    def run(self) -> None:
        """The firmware thread: boot, run, and boot again after a reset, until halted."""
        foreign = self.faults.plan.foreign
        while not self._halt.is_set():
            try:
                try:
                    if foreign:
                        self.faults.ledger.inject("foreign")
                        _run_foreign(self, foreign)
                    else:
                        self._boot()
                except Exception as exc:  # noqa: BLE001 - a crash: the board would stop here
                    self.last_error = f"{type(exc).__name__}: {exc}"
                    self._print("Traceback (most recent call last):", self.last_error)
                # code.py ended or crashed: CircuitPython idles until a reset or reload.
                while True:
                    self.sleep(0.2)
            except _Halt:
                return
            except _Reset as reset:
                if reset.disconnect:
                    self.link.close()
                    if self._halt.wait(self.clock.wall_s(self.faults.plan.down_s)):
                        return
                    self.link.open()
                elif self.link.is_open:
                    self.link.write(BANNER)

    def halt(self) -> None:
        self._halt.set()


def _run_foreign(machine: Machine, kind: str) -> None:
    """Something on the port that is not a station rig."""
    link = machine.link
    if kind == "gps":
        n = 0
        while True:
            n += 1
            sentence = f"GPGGA,{120000 + n:06d}.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,,M,,"
            checksum = 0
            for ch in sentence.encode():
                checksum ^= ch
            link.write(f"${sentence}*{checksum:02X}\r\n".encode())
            machine.sleep(1.0)
            link.read_available()
    # The CircuitPython console after code.py ended: the first key enters the REPL (banner
    # and prompt), after that it echoes what it is sent.
    in_repl = False
    while True:
        machine.wait_input(1.0)
        machine.checkpoint()
        data = link.read_available()
        if not data:
            continue
        if not in_repl:
            in_repl = True
            link.write(b"\r\nAdafruit CircuitPython 9.2.1 on 2024-11-20; "
                       b"Adafruit Trinket M0 with samd21e18\r\n>>> ")
            data = data[1:]
        if data:
            link.write(data.replace(b"\r", b"\r\n>>> "))


class VirtualRig:
    """A virtual station rig on a pseudo-terminal, running the real firmware in a thread.

    ``VirtualRig(source=..., faults="drop=0.01", seed=1).start()`` returns the device path to
    open with pyserial; ``mount(source)`` swaps the bench physics under test while it runs;
    ``stop()`` halts the firmware, closes the pty and returns the :class:`Ledger` (also
    written as JSON if ``ledger`` was given as a path). ``seed`` seeds the fault draws.
    """

    def __init__(
        self,
        source: BenchSource | None = None,
        *,
        faults: FaultPlan | str | None = None,
        ledger: Ledger | str | os.PathLike[str] | None = None,
        seed: int | None = 0,
        time_scale: float = 1.0,
        firmware_dir: Path | str = FIRMWARE_DIR,
        link_path: Path | str | None = None,
    ) -> None:
        plan = faults if isinstance(faults, FaultPlan) else FaultPlan.parse(faults)
        self.plan = plan
        self.seed = seed
        #: where stop() writes the ledger as JSON, when ``ledger`` was given as a path
        self.ledger_path = None if ledger is None or isinstance(ledger, Ledger) else Path(ledger)
        # Keep every frame only when someone will compare with it (a long demo would grow).
        record = ledger is not None or plan.any
        self.ledger = ledger if isinstance(ledger, Ledger) else Ledger(plan, seed, record_frames=record)
        if link_path is not None:
            link = Path(link_path).expanduser().absolute()
            if link.exists() and not link.is_symlink():
                raise SimulationError(f"{link} exists and is not a symlink; choose another path")
            if not link.parent.is_dir():
                raise SimulationError(f"folder of {link} does not exist")
            self._dir = None
        else:
            self._dir = Path(tempfile.mkdtemp(prefix="station-sim-"))
            link = self._dir / "rig"
        self.link = PtyLink(link, self.ledger)
        self._source = source
        self.clock = RigClock(time_scale)
        self.faults = WireFaults(plan, self.ledger, random.Random(seed))
        self.machine = Machine(
            source if source is not None else RestingBench(),
            clock=self.clock,
            link=self.link,
            faults=self.faults,
            firmware_dir=Path(firmware_dir),
        )
        self._thread: threading.Thread | None = None

    @property
    def path(self) -> str:
        """The device path (a symlink to the current pty; stable across disconnects)."""
        return str(self.link.link_path)

    @property
    def slave_path(self) -> str:
        """The pty's own slave device (/dev/pts/N); changes when a fault disconnects the rig."""
        return self.link.slave_path

    def now_s(self) -> float:
        """The rig's clock: seconds since it was created (what ``t0_s`` of a source means)."""
        return self.clock.now_s()

    @property
    def console(self) -> list[str]:
        """What the firmware printed on its console (the REPL channel), most recent last."""
        return list(self.machine.console)

    def start(self) -> str:
        if self._thread is not None:
            raise SimulationError("the virtual rig is already running")
        self.link.open()
        self._write_note()
        self._thread = threading.Thread(target=self.machine.run, name="virtual-rig", daemon=True)
        self._thread.start()
        return self.path

    def unplug(self) -> None:
        """Pull the cable now: the pty closes, and after the fault plan's ``down_s`` the rig
        comes back at the same path and boots again (as ``disconnect_at``)."""
        self.faults.schedule("disconnect", self.clock.now_s())

    def mount(self, source: BenchSource) -> None:
        """Swap the bench physics (thread-safe; the next conversion sees the new source)."""
        self.machine.mount(source)
        self._source = source
        self._write_note()

    def _write_note(self) -> None:
        """Say beside the link that this rig is virtual, with its seed and the mounted truth
        (:mod:`station.storage.provenance`; a recording copies it into the run)."""
        from station.storage.provenance import write_virtual_note

        truth = getattr(self._source, "truth", None)
        try:
            write_virtual_note(self.path, {"rig": "virtual", "seed": self.seed,
                                           "faults": self.plan.to_spec() if self.plan.any else "",
                                           "truth": truth() if callable(truth) else None})
        except OSError:
            pass  # a read-only folder: runs will not know they were simulated, nothing else

    def stop(self, timeout_s: float = 5.0) -> Ledger:
        self.machine.halt()
        if self._thread is not None:
            self._thread.join(timeout_s)
            if self._thread.is_alive():
                raise SimulationError("the virtual rig's firmware thread did not stop")
        self.ledger.overflow_bytes = self.link.overflow_bytes
        self.link.close()
        from station.storage.provenance import virtual_note_path

        virtual_note_path(self.path).unlink(missing_ok=True)
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
        if self.ledger_path is not None:
            self.ledger.write(self.ledger_path)
        return self.ledger

    def __enter__(self) -> "VirtualRig":
        if self._thread is None:
            self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
