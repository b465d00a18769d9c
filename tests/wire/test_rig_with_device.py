"""The same checks against the virtual rig and, when STATION_RIG_PORT names one, a real rig.

    STATION_RIG_PORT=/dev/ttyACM1 pytest tests/wire/test_rig_with_device.py
"""

from __future__ import annotations

import os

import pytest

from station.acquire.client import RigClient
from station.acquire.protocol import SequenceTracker
from station.acquire.transport import open_transport

from fake_rig import SineBench


@pytest.fixture(params=["virtual", "device"])
def rig_port(request, rig_factory):
    if request.param == "device":
        port = os.environ.get("STATION_RIG_PORT")
        if not port:
            pytest.skip("no real rig: set STATION_RIG_PORT to its data port")
        return port
    return rig_factory(SineBench()).path


def test_identity_and_a_clean_stream(rig_port):
    with RigClient(open_transport(rig_port)) as client:
        identity = client.identify()
        assert identity.firmware == "station-rig" and identity.protocol_version == 1
        assert identity.adc == "ads1115"
        client.configure(rate_sps=860, gain="2/3")
        tracker = SequenceTracker()
        client.start()
        received = 0
        while received < 300:
            block = client.read(1.0)
            tracker.update(block.samples)
            received += len(block.samples)
        sent = client.stop()
        tracker.update(client.read(0.1).samples)
        tracker.finish(sent)
        status = client.status()
    assert tracker.stats.missing == 0 and tracker.stats.resets == 0
    assert tracker.stats.received == sent
    assert client.stats.corrupt == 0
    assert status.i2c_errors == 0 and status.total >= sent
