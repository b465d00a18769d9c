"""Reading a run file that may be damaged, with a deadline: a helper process reads it first.

Some damage (zeroed object headers, for one) sends HDF5 into an endless loop inside C code,
which no Python thread can interrupt, and which would hang every later h5py call of the
process. So before a reader in this process touches a file that no live writer holds,
:func:`check_readable` has one long-lived helper process (``python -m
station.storage.probe``, started on first use) read all of it; a helper that does not answer
within the deadline is killed, the file is named damaged, and a fresh helper serves the
next file. The helper costs one interpreter start per process and a second read per file.
"""

from __future__ import annotations

import atexit
import os
import select
import subprocess
import sys
import threading
from pathlib import Path

from station.errors import RunFormatError

#: A damaged file is diagnosed within this (plus the file's reading time below).
DEADLINE_S = 1.0
#: Reading a good file in the helper takes about this long per byte; bigger files get longer.
_SECONDS_PER_BYTE = 1 / 50e6
#: How long the helper may take to start (an interpreter, h5py and pandas on a busy machine).
_START_S = 60.0
_READY = "ready"

_lock = threading.Lock()
_helper: subprocess.Popen | None = None


def check_readable(path: str | Path) -> None:
    """Raise :class:`RunFormatError` if reading ``path`` fails or does not finish in time.

    Skipped (returns at once) when ``STATION_NO_PROBE`` is set, inside the helper itself.
    """
    if os.environ.get("STATION_NO_PROBE"):
        return
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError:
        return  # the reader says "no such run file"
    deadline_s = DEADLINE_S + size * _SECONDS_PER_BYTE
    with _lock:
        helper = _running_helper()
        if helper is None:
            return  # no helper (cannot start a process here): read in-process as before
        try:
            helper.stdin.write(os.fsencode(str(path.resolve())).hex() + "\n")  # type: ignore[union-attr]
            helper.stdin.flush()  # type: ignore[union-attr]
            answer = _read_line(helper, deadline_s)
        except OSError:
            answer = None
        if answer is None:
            _stop_helper()
            raise RunFormatError(
                f"{path.name} is damaged: reading it did not finish in {deadline_s:.1f} s "
                "(HDF5 loops on its metadata)")
    if answer != "ok":
        raise RunFormatError(answer.removeprefix("error ") or f"{path.name} is damaged")


def _running_helper() -> subprocess.Popen | None:
    global _helper
    if _helper is not None and _helper.poll() is None:
        return _helper
    env = {**os.environ, "STATION_NO_PROBE": "1"}
    try:
        _helper = subprocess.Popen(
            [sys.executable, "-m", "station.storage.probe"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env,
        )
    except OSError:
        _helper = None
        return None
    if _read_line(_helper, _START_S) != _READY:
        _stop_helper()
        return None
    return _helper


def _read_line(proc: subprocess.Popen, timeout_s: float) -> str | None:
    ready, _, _ = select.select([proc.stdout], [], [], timeout_s)
    if not ready:
        return None
    line = proc.stdout.readline()  # type: ignore[union-attr]
    return line.rstrip("\n") if line else None


def _stop_helper() -> None:
    global _helper
    if _helper is not None:
        try:
            _helper.kill()
            _helper.wait(5)
        except (OSError, subprocess.TimeoutExpired):
            pass
        for stream in (_helper.stdin, _helper.stdout):
            try:
                stream.close()  # type: ignore[union-attr]
            except OSError:
                pass
    _helper = None


atexit.register(_stop_helper)


def _serve() -> None:
    """The helper: one hex-encoded path per line in, ``ok`` or ``error <message>`` out."""
    from station.errors import StationError
    from station.storage.reader import load_run

    print(_READY, flush=True)
    for line in sys.stdin:
        path = os.fsdecode(bytes.fromhex(line.strip()))
        try:
            load_run(path)
            answer = "ok"
        except StationError as exc:
            answer = "error " + " ".join(str(exc).split())
        except Exception as exc:  # noqa: BLE001 - any failure to read is damage to report
            answer = f"error {Path(path).name} is damaged: {type(exc).__name__}: " + " ".join(str(exc).split())
        print(answer, flush=True)


if __name__ == "__main__":
    _serve()
