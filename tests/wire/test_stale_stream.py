"""A rig left streaming by a session that ended without ``stop`` (a killed program): the next
session's samples start at the rig's ``start`` reply, never with the old stream's."""

from __future__ import annotations

import time

import numpy as np

from station.acquire.client import RigClient
from station.acquire.protocol import SequenceTracker
from station.acquire.transport import open_transport

from fake_rig import SineBench


def _abandon_a_stream(path: str) -> None:
    old = RigClient(open_transport(path))
    old.identify()
    old.start()
    old.read(0.2)
    old.transport.close()  # gone without stop, as after kill -9


def test_start_discards_samples_of_an_earlier_stream(rig_factory):
    rig = rig_factory(SineBench())
    _abandon_a_stream(rig.path)
    time.sleep(0.3)
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        time.sleep(0.05)  # the old stream keeps arriving meanwhile
        client.start()
        tracker = SequenceTracker()
        seqs = []
        while len(seqs) < 200:
            block = client.read(1.0)
            tracker.update(block.samples)
            seqs.extend(block.samples["seq"].tolist())
        sent = client.stop()
        tracker.update(client.read(0.1).samples)
        tracker.finish(sent)
    assert seqs[0] == 0 and np.all(np.diff(seqs) == 1)  # was the old stream's seq, then 0
    assert client.stale_samples > 0  # the situation did arise
    assert tracker.stats.missing == 0 and tracker.stats.resets == 0
