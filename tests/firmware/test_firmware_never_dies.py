"""The firmware never dies silently: an unexpected exception becomes a ``crash`` error frame
and the firmware carries on; a stream goes on with a continuous seq."""

from __future__ import annotations

import threading
import time

import numpy as np

from station.acquire.client import RigClient
from station.acquire.protocol import ErrorNotice
from station.acquire.transport import open_transport

from fake_rig import ConstantBench


class FlakyBench(ConstantBench):
    """Raises an exception no firmware code expects, on the calls it is told to."""

    def __init__(self) -> None:
        super().__init__()
        self.fail = threading.Event()

    def pin_voltages(self, t_s: float):
        if self.fail.is_set():
            self.fail.clear()
            raise ZeroDivisionError("a bench that misbehaves once")
        return super().pin_voltages(t_s)


def test_an_unexpected_exception_is_reported_and_the_stream_goes_on(rig_factory):
    bench = FlakyBench()
    rig = rig_factory(bench)
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        client.start()
        seqs, errors = [], []
        while len(seqs) < 100:
            block = client.read(1.0)
            seqs.extend(block.samples["seq"].tolist())
        bench.fail.set()
        deadline = time.monotonic() + 10
        while len(seqs) < 300 and time.monotonic() < deadline:
            block = client.read(1.0)
            seqs.extend(block.samples["seq"].tolist())
            errors += [m for m in block.messages if isinstance(m, ErrorNotice)]
        sent = client.stop()
        seqs.extend(client.read(0.1).samples["seq"].tolist())
    assert [e.code for e in errors] == ["crash"]
    assert "ZeroDivisionError" in errors[0].message
    assert len(seqs) >= 300  # the stream went on after the exception
    assert seqs[0] == 0 and np.all(np.diff(seqs) == 1) and len(seqs) == sent
    assert any("ZeroDivisionError" in line for line in rig.console)


def test_the_firmware_bounds_its_writes(rig_factory):
    """CircuitPython's usb_cdc write blocks for ever by default when the host stops reading;
    the firmware sets a write timeout so it can still answer the next session."""
    rig = rig_factory(ConstantBench())
    with RigClient(open_transport(rig.path)) as client:
        client.identify()  # the firmware is up and has set its port
    assert rig.machine.serial is not None and rig.machine.serial.write_timeout == 1.0
