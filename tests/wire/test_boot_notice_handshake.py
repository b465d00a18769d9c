"""A boot notice that arrives before or during the handshake (identify, configure, start)
belongs to the boot the handshake handled: it must not be taken for a reset once streaming.
One that arrives after the ``start`` reply is a real reset (see test_faults.py for one
mid-stream)."""

from __future__ import annotations

import os
import select
import threading
import time
import tty

from station.acquire.client import RigClient
from station.acquire.protocol import BootNotice, Decoded, FrameDecoder, SequenceTracker
from station.acquire.transport import open_transport
from station.firmware import protocol as wire

from fake_rig import ConstantBench


class CommandLog:
    """Wraps a transport's ``write``: (command letter, client.streaming) of every frame sent."""

    def __init__(self, client: RigClient) -> None:
        self.sent: list[tuple[str, bool]] = []
        self._client = client
        self._write = client.transport.write
        client.transport.write = self._log  # type: ignore[method-assign]

    def _log(self, frame: bytes) -> None:
        self.sent.append((chr(frame[2]), self._client.streaming))
        self._write(frame)


def _wait_for_boot(rig, boots: int, timeout_s: float = 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while rig.machine.boots < boots:
        assert time.monotonic() < deadline, "the virtual rig did not reboot"
        time.sleep(0.02)
    time.sleep(0.1)  # its boot notice follows the boot at once


def test_a_fresh_rigs_boot_notice_is_not_a_reset_once_streaming(rig_factory):
    # The rig reboots once the port is open, so its boot notice waits, unread, in the port
    # (as a rig plugged in just before the station opens it): the handshake reads it.
    rig = rig_factory(ConstantBench(), faults="reset_at=0.3s")
    client = RigClient(open_transport(rig.path))
    log = CommandLog(client)
    try:
        _wait_for_boot(rig, 2)
        client.identify()
        assert any(isinstance(m, BootNotice) for part, _ in client._pending for m in part.messages)
        client.configure(rate_sps=860, gain="2/3")
        client.start()
        tracker = SequenceTracker()
        seqs: list[int] = []
        boots: list[BootNotice] = []
        deadline = time.monotonic() + 10.0
        while len(seqs) < 200:
            assert time.monotonic() < deadline, f"only {len(seqs)} samples"
            block = client.read(0.2)  # raised DeviceError (configure refused) before the fix
            tracker.update(block.samples,
                           [m.at_sample for m in block.messages if isinstance(m, BootNotice)])
            seqs.extend(block.samples["seq"].tolist())
            boots += [m for m in block.messages if isinstance(m, BootNotice)]
        sent = client.stop()
        tracker.update(client.read(0.1).samples)
        tracker.finish(sent)
    finally:
        client.close()
    assert client.restarts == 0
    assert boots == []  # the handshake's boot is not reported as one in the stream
    assert [c for c, streaming in log.sent if streaming and c != "H"] == []  # nothing but stop
    assert [c for c, _ in log.sent] == ["I", "C", "G", "H"]
    assert seqs[0] == 0
    assert tracker.stats.resets == 0 and tracker.stats.missing == 0
    assert rig.stop().boots == 2


CONFIG = "rate=860;gain=2/3;channels=012;supply_every=16;period_ms=0;contact=1"
BOOT = bytes(wire.pack_text(wire.T_BOOT, "fw=station-rig;ver=1.0.0;proto=1;board=sim;adc=ads1115"))


def _reply(command: int, text: str = CONFIG) -> bytes:
    return bytes(wire.pack_text(command + wire.REPLY_OFFSET, text))


def _samples(n: int) -> bytes:
    buf = wire.new_sample_buffer()
    out = b""
    for seq in range(n):
        wire.pack_sample(buf, seq, 1000 + seq, 100, 200, 300, 0)
        out += bytes(buf)
    return out


class ScriptedRig:
    """A device on a real pty that answers the k-th frame of each command with
    ``answers[command][k]`` (the last one again after that): for wire orders the virtual
    rig cannot be made to produce on cue."""

    def __init__(self, answers: dict[str, list[bytes]]) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.path = os.ttyname(self._slave)
        self.answers = answers
        self.received: list[str] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        decoder = FrameDecoder()
        while not self._stop.is_set():
            if not select.select([self.master], [], [], 0.05)[0]:
                continue
            for m in decoder.feed(os.read(self.master, 4096)).messages:
                script = self.answers.get(m.command, [b""])
                k = sum(c == m.command for c in self.received)
                self.received.append(m.command)
                os.write(self.master, script[min(k, len(script) - 1)])

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        os.close(self.master)
        os.close(self._slave)


def test_a_boot_notice_right_after_the_start_reply_is_a_reset():
    # The rig resets just after it started: its boot notice comes in the same read as the
    # start reply. That stream is gone, so the client configures and starts it again.
    rig = ScriptedRig({
        "identify": [_reply(wire.T_IDENTIFY, "fw=station-rig;ver=1.0.0;proto=1;board=sim;"
                            "adc=ads1115;addr=0x48;" + CONFIG)],
        "configure": [_reply(wire.T_CONFIGURE)],
        "start": [_reply(wire.T_START, "seq=0;" + CONFIG) + _samples(3) + BOOT,
                  _reply(wire.T_START, "seq=0;" + CONFIG) + _samples(5)],
        "stop": [_reply(wire.T_STOP, "sent=5")],
    })
    client = RigClient(open_transport(rig.path), reply_timeout_s=0.5)
    try:
        client.identify()
        client.configure(rate_sps=860)
        client.start()
        block = client.read(0.5)
        assert client.restarts == 1
        assert rig.received == ["identify", "configure", "start", "configure", "start"]
        boots = [m.at_sample for m in block.messages if isinstance(m, BootNotice)]
        assert boots == [3]  # visible to the caller, after the 3 samples of the lost stream
        block = Decoded.concat([block, client.read(0.5)])
        assert block.samples["seq"].tolist() == [0, 1, 2, 0, 1, 2, 3, 4]
        client.stop()
    finally:
        client.close()
        rig.close()
