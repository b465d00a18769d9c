"""Find the rig on USB: a Trinket M0 running CircuitPython (VID:PID 239A:801F), data port.

CircuitPython with ``usb_cdc.enable(console=True, data=True)`` presents two serial ports
with the same VID, PID and serial number: the console (REPL, USB interface 0) and the data
channel (interface 2) that the station protocol runs on. They are told apart by the USB
interface string ("CircuitPython CDC2 control" for the data channel) or, when the platform
does not report it, by the interface number at the end of the USB location ("...:1.2").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from station.errors import DiscoveryError

RIG_VID = 0x239A
RIG_PID = 0x801F
BOOTLOADER_PID = 0x001E


@dataclass(frozen=True)
class PortInfo:
    """The facts about one serial port that discovery uses (from pyserial's ListPortInfo)."""

    device: str
    vid: int | None = None
    pid: int | None = None
    serial_number: str | None = None
    interface: str | None = None
    location: str | None = None
    description: str = ""

    def describe(self) -> str:
        ids = f"{self.vid:04X}:{self.pid:04X}" if self.vid is not None and self.pid is not None else "no USB id"
        extra = f", {self.interface}" if self.interface else ""
        return f"{self.device} ({ids}{extra}{', ' + self.description if self.description else ''})"


def is_data_port(port: PortInfo) -> bool | None:
    """True for the CDC data channel, False for the console, None if it cannot be told."""
    if port.interface:
        if "CDC2" in port.interface:
            return True
        if "CDC" in port.interface:
            return False
    if port.location and ":" in port.location:
        tail = port.location.rsplit(":", 1)[1]
        if tail.startswith("1."):
            return tail != "1.0"
    return None


def choose_rig_port(ports: Iterable[PortInfo]) -> str:
    """The data port of the one rig among ``ports``; DiscoveryError (listing them) otherwise."""
    ports = list(ports)
    boards = [p for p in ports if p.vid == RIG_VID and p.pid == RIG_PID]
    listing = "; ".join(p.describe() for p in ports) or "no serial ports at all"
    if not boards:
        if any(p.vid == RIG_VID and p.pid == BOOTLOADER_PID for p in ports):
            raise DiscoveryError(
                "a Trinket M0 is in its UF2 bootloader (TRINKETBOOT): copy the CircuitPython "
                "UF2 to it, then run station firmware install"
            )
        raise DiscoveryError(f"no rig (USB 239A:801F, Trinket M0 with CircuitPython) found; ports: {listing}")
    data = [p for p in boards if is_data_port(p)]
    if not data:
        raise DiscoveryError(
            "found a Trinket M0 but only its console port; the data channel is off: "
            f"install the firmware (boot.py) and reset the board; ports: {listing}"
        )
    serials = {p.serial_number or p.device for p in data}
    if len(serials) > 1:
        raise DiscoveryError(
            "more than one rig connected; give the port explicitly: "
            + ", ".join(p.device for p in data)
        )
    return data[0].device


def list_ports() -> list[PortInfo]:
    """The serial ports the system reports."""
    from station.acquire.transport import list_serial_ports

    return [PortInfo(**info) for info in list_serial_ports()]


def discover_rig() -> str:
    """The device path of the connected rig's data port."""
    return choose_rig_port(list_ports())
