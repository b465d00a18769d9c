"""The installed firmware on ``micropython-m0``: a 32-bit MicroPython with the board's heap.

The virtual rig (:mod:`station.sim.rig`) runs the firmware under CPython, which cannot say
whether it fits the Trinket M0's RAM. ``micropython-m0`` (``../shared/tools`` next to the
repository, or ``$STATION_MICROPYTHON``; see its README) can: a fixed heap, CircuitPython's
object model, and stand-ins for the board's modules. :class:`M0Rig` writes the files
``station firmware install`` writes into a folder playing CIRCUITPY, runs ``code.py`` there
with a given heap, and gives the host a pty that pyserial opens, as a real board's data port:
the stand-in ``usb_cdc`` opens the slave of one pty (``STATION_DATA``), and a relay thread
copies between its master and the master of a second pty, whose slave the host opens.
"""

from __future__ import annotations

import dataclasses
import os
import re
import select
import subprocess
import tempfile
import threading
import time
import tty
from dataclasses import dataclass
from pathlib import Path

from station.errors import StationError
from station.firmware_install import install, plan_install

REPO_DIR = Path(__file__).resolve().parents[2]
#: what the stand-in modules keep, measured as tools/README.md says
STANDIN_SCRIPT = (
    "import gc\n"
    "import board, busio, digitalio, supervisor, time, usb_cdc, microcontroller\n"
    "gc.collect()\n"
    "print('standin_alloc=%d' % gc.mem_alloc())\n"
)
_PROBE = re.compile(r"alloc_per_write=([0-9.]+) low_free=(\d+)")


class MicroPythonMissing(StationError):
    """micropython-m0 is not where the station looks for it."""


def find_interpreter() -> Path | None:
    """``$STATION_MICROPYTHON``, else ``../shared/tools/micropython-m0`` next to the repository."""
    configured = os.environ.get("STATION_MICROPYTHON")
    candidates = [Path(configured)] if configured else []
    candidates.append(REPO_DIR.parent / "shared" / "tools" / "micropython-m0")
    for path in candidates:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    return None


def require_interpreter() -> Path:
    found = find_interpreter()
    if found is None:
        raise MicroPythonMissing(
            "micropython-m0 not found: set STATION_MICROPYTHON, or put it at "
            f"{REPO_DIR.parent / 'shared' / 'tools' / 'micropython-m0'}"
        )
    return found


def standin_bytes(interpreter: Path) -> int:
    """Heap bytes the interpreter and its stand-in modules keep before any firmware runs."""
    with tempfile.TemporaryDirectory() as folder:
        script = Path(folder) / "standins.py"
        script.write_text(STANDIN_SCRIPT)
        env = {k: v for k, v in os.environ.items() if not k.startswith("STATION_DATA")}
        env["MICROPYPATH"] = ".frozen"
        out = subprocess.run([str(interpreter), "-X", "heapsize=65536", str(script)],
                             capture_output=True, text=True, timeout=30, env=env).stdout
    match = re.search(r"standin_alloc=(\d+)", out)
    if not match:
        raise MicroPythonMissing(f"{interpreter} did not run the stand-in measurement: {out!r}")
    return int(match.group(1))


@dataclass(frozen=True)
class AllocProbe:
    """What STATION_ALLOC_PROBE=1 prints after the 1,500th write."""

    bytes_per_write: float
    low_free_bytes: int


class M0Rig:
    """The installed firmware running on micropython-m0 with ``heap_bytes`` of heap."""

    def __init__(self, heap_bytes: int, *, interpreter: Path | None = None,
                 alloc_probe: bool = False) -> None:
        self.heap_bytes = heap_bytes
        self.interpreter = interpreter or require_interpreter()
        self.alloc_probe = alloc_probe
        self._folder = tempfile.TemporaryDirectory(prefix="CIRCUITPY-")
        self.drive = Path(self._folder.name)
        self._fds: list[int] = []
        self._stop = threading.Event()
        self._relay: threading.Thread | None = None
        self.process: subprocess.Popen[str] | None = None
        self.path = ""

    def start(self) -> str:
        """Install, start the firmware; returns the pty path the host opens."""
        install(plan_install(), self.drive)
        board_master, board_slave = os.openpty()
        host_master, host_slave = os.openpty()
        self._fds = [board_master, board_slave, host_master, host_slave]
        tty.setraw(board_slave)
        tty.setraw(host_slave)
        self.path = os.ttyname(host_slave)
        env = dict(os.environ, MICROPYPATH=".frozen:.", STATION_DATA=os.ttyname(board_slave))
        env.pop("STATION_DATA_OUT", None)
        if self.alloc_probe:
            env["STATION_ALLOC_PROBE"] = "1"
        else:
            env.pop("STATION_ALLOC_PROBE", None)
        self.process = subprocess.Popen(
            [str(self.interpreter), "-X", f"heapsize={self.heap_bytes}", "code.py"],
            cwd=self.drive, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True,
        )
        self._relay = threading.Thread(target=self._run_relay, args=(board_master, host_master),
                                       name="m0-relay", daemon=True)
        self._relay.start()
        return self.path

    def wait_booted(self, timeout_s: float) -> bool:
        """True once the firmware has sent something (its boot notice); False if it ended
        first (a MemoryError while it compiles ends the interpreter) or within timeout_s."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process is None or self.process.poll() is not None:
                return False
            ready, _, _ = select.select([self._fds[3]], [], [], 0.05)  # not read: left for the host
            if ready:
                return True
        return False

    def _run_relay(self, board: int, host: int) -> None:
        peer = {board: host, host: board}
        while not self._stop.is_set():
            try:
                ready, _, _ = select.select([board, host], [], [], 0.05)
                for fd in ready:
                    data = os.read(fd, 65536)
                    view = memoryview(data)
                    while view:
                        view = view[os.write(peer[fd], view):]
            except OSError:  # a side closed: the run is over
                return

    def stop(self) -> str:
        """Stop the firmware and the relay; returns what the firmware printed (its console)."""
        out = ""
        if self.process is not None:
            if self.process.poll() is None:
                self.process.kill()
            out = self.process.communicate(timeout=10)[0]
            self.process = None
        self._stop.set()
        if self._relay is not None:
            self._relay.join(timeout=5)
        for fd in self._fds:
            try:
                os.close(fd)
            except OSError:
                pass
        self._fds = []
        self._folder.cleanup()
        self.console = out
        return out

    def __enter__(self) -> "M0Rig":
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def parse_probe(console: str) -> AllocProbe | None:
    match = _PROBE.search(console)
    if not match:
        return None
    return AllocProbe(float(match.group(1)), int(match.group(2)))


@dataclass(frozen=True)
class StreamRun:
    """One session with the firmware on micropython-m0, as the station runs it."""

    heap_bytes: int
    ok: bool
    samples: int = 0
    corrupt: int = 0
    gaps: int = 0
    sent: int = 0
    status: dict | None = None
    probe: AllocProbe | None = None
    console: str = ""
    error: str = ""


def stream_session(heap_bytes: int, n_samples: int, *, interpreter: Path | None = None,
                   alloc_probe: bool = False, timeout_s: float = 60.0) -> StreamRun:
    """identify, configure, start, read ``n_samples``, status, stop over the real host stack
    (RigClient on a pyserial transport); ``ok`` when all of it answered, every sample frame
    decoded (0 corrupt), seq had no gap and the stop reply counts every sample received."""
    from station.acquire.client import RigClient
    from station.acquire.transport import open_transport

    rig = M0Rig(heap_bytes, interpreter=interpreter, alloc_probe=alloc_probe)
    seqs: list[int] = []
    try:
        path = rig.start()
        if not rig.wait_booted(timeout_s):
            raise RuntimeError("the firmware did not start")
        with RigClient(open_transport(path), reply_timeout_s=2.0) as client:
            client.identify()
            client.configure(rate_sps=860, gain="2/3", channels="012", supply_every=16)
            client.start()
            deadline = time.monotonic() + timeout_s
            while len(seqs) < n_samples:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"{len(seqs)} of {n_samples} samples within {timeout_s:g} s")
                seqs += client.read(0.5).samples["seq"].tolist()
            status = dataclasses.asdict(client.status())
            sent = client.stop()
            seqs += client.read(0.2).samples["seq"].tolist()
            corrupt = client.stats.corrupt
    except Exception as exc:  # noqa: BLE001 - a failed run is a result (MemoryError on the board)
        console = rig.stop()
        return StreamRun(heap_bytes, False, len(seqs), console=console,
                         error=f"{type(exc).__name__}: {exc}")
    console = rig.stop()
    gaps = sum(1 for a, b in zip(seqs, seqs[1:]) if b != a + 1) + (1 if seqs and seqs[0] != 0 else 0)
    ok = corrupt == 0 and gaps == 0 and sent == len(seqs) and "Error" not in console
    return StreamRun(heap_bytes, ok, len(seqs), corrupt, gaps, sent, status,
                     parse_probe(console), console)
