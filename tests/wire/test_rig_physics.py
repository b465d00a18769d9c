"""The virtual rig with the real bench physics (station.sim.physics) under the firmware."""

from __future__ import annotations

import numpy as np

from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.sim.physics import make_source


def test_side_spring_bench_moves_the_pot_and_loads_the_force_sensor(rig_factory):
    source = make_source(rig="side-spring", seed=4, cut=1, speed_mm_s=20.0, dwell_s=0.1)
    rig = rig_factory(source, time_scale=4.0)
    with RigClient(open_transport(rig.path)) as client:
        client.configure(supply_every=1)
        client.start()
        blocks = []
        while sum(len(b) for b in blocks) < 1500:
            blocks.append(client.read(0.3).samples)
        client.stop()
    samples = np.concatenate(blocks)
    ratio = samples["a1"] / samples["a2"]
    assert ratio.max() - ratio.min() > 0.05  # the probe travelled (a few mm of 30 mm)
    assert samples["a0"].min() < samples["a0"][:20].mean() - 100  # force rose: A0 falls
    volts = samples["a2"] * 6.144 / 32768
    assert np.all(np.abs(volts - 5.0) < 0.1)  # the pot supply is about 5 V
