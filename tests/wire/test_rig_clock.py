"""The rig's one clock: time scale, and device ticks that wrap 65 s after boot as on a board."""

from __future__ import annotations

import time

import numpy as np

from station.acquire.client import RigClient
from station.acquire.protocol import SequenceTracker
from station.acquire.transport import open_transport
from station.firmware import protocol as wire


def test_ticks_wrap_after_65_s_and_the_host_unwraps_them(rig_factory):
    # 80 s of rig time in about 8 s: a 10 ms wall period, which a loaded machine still keeps
    # (at 40x, 2.5 ms, the emulated firmware fell behind under load and the steps spread)
    rig = rig_factory(time_scale=10.0)
    tracker = SequenceTracker()
    ticks = []
    with RigClient(open_transport(rig.path)) as client:
        client.configure(period_ms=100)
        client.start()
        while rig.now_s() < 80:
            block = client.read(0.2)
            tracked = tracker.update(block.samples)
            ticks.append(tracked.ticks_ms)
        client.stop()
    unwrapped = np.concatenate(ticks)
    raw = unwrapped % wire.TICKS_MODULUS
    assert raw.min() < 40_000 < wire.TICKS_MODULUS - 40_000 < raw.max()  # it did wrap
    steps = np.diff(unwrapped)
    assert np.all(steps > 0) and np.median(steps) == 100
    assert tracker.stats.missing == 0


def test_time_scale_speeds_up_device_time(rig_factory):
    rig = rig_factory(time_scale=4.0)
    with RigClient(open_transport(rig.path)) as client:
        client.configure(period_ms=10)
        client.start()
        t0 = time.monotonic()
        samples = []
        while time.monotonic() - t0 < 1.0:
            samples += client.read(0.2).samples["ticks_ms"].tolist()
        client.stop()
    span_ms = (samples[-1] - samples[0]) % wire.TICKS_MODULUS
    assert 3000 < span_ms < 4400  # about 4 s of rig time in 1 s of wall time
