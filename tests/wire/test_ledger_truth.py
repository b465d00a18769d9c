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
