"""The ledger says what reached the host: frames still unread in the pty when it closes (a
disconnect) are ``unread``, not ``delivered``."""

from __future__ import annotations

import time

from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.errors import DisconnectedError

from fake_rig import SineBench


def test_frames_unread_at_a_disconnect_are_not_called_delivered(rig_factory):
    rig = rig_factory(SineBench(), faults="disconnect_at=1.0s,down_s=0.3")
    received = []
    client = RigClient(open_transport(rig.path))
    try:
        client.identify()
        client.start()
        while rig.now_s() < 0.6:
            received += client.read(0.1).samples.tolist()
        time.sleep(0.6)  # the host stops reading; the pty closes with frames in it
        try:
            while True:
                received += client.read(0.1).samples.tolist()
        except DisconnectedError:
            pass
    finally:
        client.transport.close()
    ledger = rig.stop().to_json_dict()
    fates = [f["fate"] for f in ledger["frames"]]
    assert "unread" in fates
    delivered = sorted((f["seq"], f["a0"], f["a1"], f["a2"]) for f in ledger["frames"] if f["fate"] == "delivered")
    got = sorted((s, a0, a1, a2) for s, _t, a0, a1, a2, _c in received)
    assert got == delivered
    assert ledger["delivered"] == len(delivered)


def test_the_streamed_ledger_file_is_the_ledger(tmp_path):
    import json

    import pytest

    from station.sim.faults import FaultPlan, Ledger

    for n in (0, 1, 10_000, 10_001, 23_456):  # around the writer's batches of 10,000
        ledger = Ledger(FaultPlan.parse("drop=0.1"), seed=3)
        for i in range(n):
            ledger.frame(i, i % 300, -i % 200, 7, i % 2, "dropped" if i % 7 == 0 else "delivered")
        path = ledger.write(tmp_path / f"ledger{n}.json")
        assert json.loads(path.read_text()) == ledger.to_json_dict(), n
    with pytest.raises(ValueError):
        ledger.frame(0, 0, 0, 0, 0, "misplaced")
