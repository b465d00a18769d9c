"""USB discovery (pure choice among port descriptions) and transport edge cases."""

from __future__ import annotations

import pytest

from station.acquire.client import RigClient
from station.acquire.discovery import PortInfo, choose_rig_port, is_data_port
from station.acquire.transport import open_transport
from station.errors import DiscoveryError, NotAStationRigError, TransportError

CONSOLE = PortInfo("/dev/ttyACM0", 0x239A, 0x801F, "ABC", "CircuitPython CDC control", "1-1:1.0", "Trinket M0")
DATA = PortInfo("/dev/ttyACM1", 0x239A, 0x801F, "ABC", "CircuitPython CDC2 control", "1-1:1.2", "Trinket M0")
OTHER = PortInfo("/dev/ttyUSB0", 0x0403, 0x6001, "FT1", None, "1-2:1.0", "FT232R")


def test_the_data_port_is_chosen_not_the_console():
    assert choose_rig_port([OTHER, CONSOLE, DATA]) == "/dev/ttyACM1"
    assert is_data_port(CONSOLE) is False and is_data_port(DATA) is True


def test_the_data_port_is_found_by_location_when_no_interface_string():
    console = PortInfo("/dev/ttyACM0", 0x239A, 0x801F, "S", None, "1-1:1.0")
    data = PortInfo("/dev/ttyACM1", 0x239A, 0x801F, "S", None, "1-1:1.2")
    assert choose_rig_port([data, console]) == "/dev/ttyACM1"


def test_no_rig_lists_the_ports_seen():
    with pytest.raises(DiscoveryError, match=r"no rig .*ttyUSB0 \(0403:6001"):
        choose_rig_port([OTHER])
    with pytest.raises(DiscoveryError, match="no serial ports at all"):
        choose_rig_port([])


def test_console_only_means_boot_py_is_missing():
    with pytest.raises(DiscoveryError, match="data channel is off"):
        choose_rig_port([CONSOLE])


def test_bootloader_is_recognised():
    with pytest.raises(DiscoveryError, match="bootloader"):
        choose_rig_port([PortInfo("/dev/ttyACM0", 0x239A, 0x001E)])


def test_two_rigs_need_an_explicit_port():
    data2 = PortInfo("/dev/ttyACM3", 0x239A, 0x801F, "XYZ", "CircuitPython CDC2 control", "1-3:1.2")
    with pytest.raises(DiscoveryError, match="more than one rig.*ttyACM1.*ttyACM3"):
        choose_rig_port([CONSOLE, DATA, data2])


def test_a_loopback_echoing_our_frames_is_not_a_rig():
    client = RigClient(open_transport("loop://"), reply_timeout_s=0.3)
    with pytest.raises(NotAStationRigError, match="echoes"):
        client.identify()
    client.close()


def test_open_errors_are_transport_errors(tmp_path):
    with pytest.raises(TransportError, match="no such serial port"):
        open_transport(str(tmp_path / "nothing"))
    not_a_tty = tmp_path / "file"
    not_a_tty.write_text("x")
    with pytest.raises(TransportError, match="not a serial port"):
        open_transport(str(not_a_tty))
    with pytest.raises(TransportError):
        open_transport("nosuchscheme://x")


def test_a_port_in_use_says_so(rig_factory):
    from fake_rig import ConstantBench

    rig = rig_factory(ConstantBench())
    first = open_transport(rig.path)
    try:
        with pytest.raises(TransportError, match="in use by another program"):
            open_transport(rig.path)
    finally:
        first.close()
