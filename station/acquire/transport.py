"""Byte transport to the rig: the only module of the station that imports ``serial``.

``open_transport("/dev/ttyACM1")`` or any pyserial URL (``loop://``, ``socket://host:port``,
``rfc2217://...``). Errors become :class:`~station.errors.TransportError` (cannot open) and
:class:`~station.errors.DisconnectedError` (the port went away while open).
"""

from __future__ import annotations

import os
import threading

import serial

from station.errors import DisconnectedError, TransportError

#: USB CDC ignores the baud rate; a real UART bridge would need this one.
DEFAULT_BAUDRATE = 115200


class Transport:
    """An open serial port: ``write(bytes)``, ``read(timeout_s) -> bytes``, ``close()``."""

    def __init__(self, port: serial.SerialBase, name: str) -> None:
        self._port = port
        self.name = name

    @property
    def is_open(self) -> bool:
        return bool(self._port.is_open)

    def write(self, data: bytes) -> None:
        try:
            self._port.write(data)
            self._port.flush()
        except (serial.SerialException, OSError) as exc:
            raise DisconnectedError(f"lost the rig on {self.name} while writing: {exc}") from exc

    def read(self, timeout_s: float, max_bytes: int = 1 << 20) -> bytes:
        """What is waiting, or the first bytes within ``timeout_s`` (b"" if none came)."""
        port = self._port
        try:
            waiting = port.in_waiting
            if waiting:
                return port.read(min(waiting, max_bytes))
            timeout_s = max(0.0, timeout_s)
            if port.timeout != timeout_s:  # pyserial reconfigures the tty on every change
                port.timeout = timeout_s
            first = port.read(1)
            if not first:
                return b""
            waiting = port.in_waiting
            return first + port.read(min(waiting, max_bytes)) if waiting else first
        except (serial.SerialException, OSError) as exc:
            raise DisconnectedError(f"lost the rig on {self.name}: {exc}") from exc

    def discard_input(self) -> None:
        """Drop whatever the device sent before now (stale frames from an earlier session)."""
        try:
            self._port.reset_input_buffer()
        except (serial.SerialException, OSError, AttributeError):
            pass

    def close(self) -> None:
        try:
            self._port.close()
        except (serial.SerialException, OSError):
            pass

    def __enter__(self) -> "Transport":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_transport(port_or_url: str, *, baudrate: int = DEFAULT_BAUDRATE) -> Transport:
    """Open a serial device path or pyserial URL; :class:`TransportError` if it cannot."""
    if not port_or_url:
        raise TransportError("no serial port given")
    try:
        if "://" in port_or_url:
            port = serial.serial_for_url(port_or_url, baudrate=baudrate, timeout=0.1)
        else:
            if not os.path.exists(port_or_url):
                raise TransportError(f"no such serial port: {port_or_url}")
            if os.path.isdir(port_or_url):
                raise TransportError(f"{port_or_url} is a folder, not a serial port")
            if os.path.isfile(port_or_url):
                raise TransportError(f"{port_or_url} is a regular file, not a serial port")
            port = serial.Serial(port_or_url, baudrate=baudrate, timeout=0.1, exclusive=True)
    except TransportError:
        raise
    except (serial.SerialException, OSError, ValueError) as exc:
        if "Inappropriate ioctl" in str(exc):  # ENOTTY: a device, but not a terminal
            raise TransportError(f"{port_or_url} is not a serial port (it is not a terminal device)") from exc
        if "exclusively lock" in str(exc):
            raise TransportError(
                f"{port_or_url} is in use by another program (another station command, the app, "
                "or a serial monitor): close it first") from exc
        raise TransportError(f"cannot open {port_or_url}: {exc}") from exc
    return Transport(port, port_or_url)


def reopen_transport(
    transport: Transport, *, timeout_s: float, poll_s: float = 0.1, stop: threading.Event | None = None
) -> Transport:
    """Open the same port again once it reappears (after an unplug), within ``timeout_s``.
    ``stop`` (a :class:`threading.Event`) set while waiting ends the wait at once."""
    import time

    transport.close()
    deadline = time.monotonic() + timeout_s
    last: TransportError | None = None
    while True:
        if stop is not None and stop.is_set():
            raise DisconnectedError(f"stopped while waiting for the rig on {transport.name} to come back")
        try:
            return open_transport(transport.name)
        except TransportError as exc:
            last = exc
        if time.monotonic() >= deadline:
            raise DisconnectedError(
                f"the rig on {transport.name} did not come back within {timeout_s:g} s ({last})"
            )
        if stop is not None:
            stop.wait(poll_s)
        else:
            time.sleep(poll_s)


def list_serial_ports() -> list[dict]:
    """The system's serial ports as plain dicts (device, vid, pid, serial_number, interface,
    location, description) for :mod:`station.acquire.discovery`."""
    from serial.tools import list_ports

    return [
        {
            "device": p.device,
            "vid": p.vid,
            "pid": p.pid,
            "serial_number": p.serial_number,
            "interface": p.interface,
            "location": p.location,
            "description": p.description or "",
        }
        for p in list_ports.comports()
    ]
