"""Scripted exchanges with the real firmware (code.py on the host modules) over a real pty."""

from __future__ import annotations

import time

import pytest
import serial

from station.acquire.client import RigClient
from station.acquire.protocol import BootNotice, ErrorNotice, FrameDecoder, Reply, encode_command
from station.acquire.transport import open_transport
from station.errors import DeviceError
from station.sim.ads1115 import volts_to_code

from fake_rig import ConstantBench, SineBench


def exchange(port: serial.Serial, decoder: FrameDecoder, command: str, fields=None, timeout_s=2.0):
    """Send one command frame; return the first reply or error frame that answers it."""
    port.write(encode_command(command, fields))
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for message in decoder.feed(port.read(max(1, port.in_waiting))).messages:
            if isinstance(message, (Reply, ErrorNotice)) and message.command == command:
                return message
    raise AssertionError(f"no answer to {command}")


def expected_protocol(path: str, script):
    """Run (command, fields, check) triples in order; check(message) asserts on the answer."""
    with serial.Serial(path, timeout=0.2) as port:
        decoder = FrameDecoder()
        for command, fields, check in script:
            check(exchange(port, decoder, command, fields))
        return decoder


def test_boot_notice_then_identify_configure_start_stop(rig_factory):
    # The power-on notice may come before the port is opened (pyserial flushes it), so a
    # reset after opening shows the boot notice the firmware sends on every start.
    rig = rig_factory(ConstantBench((2.5, 1.0, 5.0, 0)), faults="reset_at=0.4s")
    with serial.Serial(rig.path, timeout=0.5) as port:
        decoder = FrameDecoder()
        boot = []
        deadline = time.monotonic() + 3
        while not boot and time.monotonic() < deadline:
            boot = [m for m in decoder.feed(port.read(200)).messages if isinstance(m, BootNotice)]
    assert boot and boot[0].fields["fw"] == "station-rig" and boot[0].fields["proto"] == "1"
    assert decoder.stats.garbage_bytes > 0  # the CircuitPython banner before it

    def is_identity(m):
        assert isinstance(m, Reply)
        assert m.fields["fw"] == "station-rig" and m.fields["proto"] == "1"
        assert m.fields["board"] == "trinket_m0" and m.fields["adc"] == "ads1115"
        assert m.fields["gain"] == "2/3" and m.fields["rate"] == "860"

    def configured(m):
        assert isinstance(m, Reply) and m.fields["rate"] == "475" and m.fields["gain"] == "1"

    def refused(code):
        def check(m):
            assert isinstance(m, ErrorNotice) and m.code == code
        return check

    def reply_with(**fields):
        def check(m):
            assert isinstance(m, Reply)
            for key, value in fields.items():
                assert m.fields[key] == value
        return check

    decoder = expected_protocol(rig.path, [
        ("identify", None, is_identity),
        ("configure", {"rate": 475, "gain": "1"}, configured),
        ("configure", {"rate": 500}, refused("bad_config")),
        ("configure", {"gain": "3"}, refused("bad_config")),
        ("configure", {"colour": "red"}, refused("bad_config")),
        ("status", None, reply_with(streaming="0", sent="0")),
        ("ping", {"n": 7}, reply_with(n="7")),
        ("start", None, reply_with(seq="0")),
        ("configure", {"rate": 500}, refused("bad_config")),  # a bad one leaves it streaming
        ("status", None, reply_with(streaming="1")),
        # a valid configure ends the stream (the host that started it is gone or done)
        ("configure", {"rate": 860}, reply_with(rate="860")),
        ("status", None, reply_with(streaming="0")),
        ("start", None, reply_with(seq="0")),
        ("stop", None, lambda m: int(m.fields["sent"]) > 0),
        ("status", None, reply_with(streaming="0")),
    ])
    assert decoder.stats.corrupt == 0


def test_samples_carry_the_emulated_chip_codes(rig_factory):
    volts = (1.7, 2.2, 4.9, 0.0)
    rig = rig_factory(ConstantBench(volts, contact=True))
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        client.configure(rate_sps=860, gain="2/3", supply_every=4)
        client.start()
        got = []
        while sum(len(b.samples) for b in got) < 50:
            got.append(client.read(0.5))
        sent = client.stop()
    samples = [row for b in got for row in b.samples.tolist()]
    assert sent >= len(samples) >= 50
    assert [s[0] for s in samples] == list(range(len(samples)))  # seq from 0, no gaps
    first = samples[0]
    assert first[2:] == (volts_to_code(1.7, 6.144), volts_to_code(2.2, 6.144), volts_to_code(4.9, 6.144), 1)
    ticks = [s[1] for s in samples]
    assert all(((b - a) % 2**29) < 50 for a, b in zip(ticks, ticks[1:]))


def test_channel_selection_and_frame_period(rig_factory):
    rig = rig_factory(ConstantBench((1.0, 2.0, 3.0, 0.0)))
    with RigClient(open_transport(rig.path)) as client:
        config = client.configure(channels="0", period_ms=20, contact=False)
        assert config.channels == "0" and config.period_ms == 20 and not config.contact
        client.start()
        t0 = time.monotonic()
        block = client.read(0.3)
        samples = list(block.samples.tolist())
        while len(samples) < 10:
            samples += client.read(0.5).samples.tolist()
        elapsed = time.monotonic() - t0
        client.stop()
    assert all(s[3] == 0 and s[4] == 0 for s in samples)  # A1/A2 not read
    ticks = [s[1] for s in samples]
    steps = sorted((b - a) % 2**29 for a, b in zip(ticks, ticks[1:]))
    median = steps[len(steps) // 2]
    assert steps[0] >= 5 and 17 <= median <= 26, steps  # a 20 ms schedule, with host jitter
    assert elapsed > 0.15


def test_contact_switch_follows_the_bench(rig_factory):
    rig = rig_factory(SineBench(freq_hz=4.0))
    with RigClient(open_transport(rig.path)) as client:
        client.configure(period_ms=5)
        client.start()
        contact = []
        deadline = time.monotonic() + 3
        while len(contact) < 150 and time.monotonic() < deadline:
            contact += client.read(0.3).samples["contact"].tolist()
        client.stop()
    assert 0 < sum(contact) < len(contact)


def test_mount_swaps_the_bench_while_streaming(rig_factory):
    rig = rig_factory(ConstantBench((1.0, 1.0, 5.0, 0)))
    def some_a0(client):
        values: list[int] = []
        while len(values) < 20:
            values += client.read(0.5).samples["a0"].tolist()
        return values

    with RigClient(open_transport(rig.path)) as client:
        client.start()
        before = some_a0(client)
        rig.mount(ConstantBench((3.0, 1.0, 5.0, 0)))
        time.sleep(0.05)
        client.read(0.1)
        after = some_a0(client)[5:]
        client.stop()
    assert set(before) == {volts_to_code(1.0, 6.144)}
    assert after and set(after) == {volts_to_code(3.0, 6.144)}


def test_a_refused_command_raises_device_error(rig_factory):
    rig = rig_factory()
    with RigClient(open_transport(rig.path)) as client:
        with pytest.raises(DeviceError, match="rate must be one of"):
            client.configure(rate_sps=1000)
        status = client.status()
        assert status.adc == "ads1115" and status.i2c_errors == 0 and not status.streaming
        assert client.ping() < 1.0


def test_corrupt_and_non_ascii_commands_are_counted_and_survived(rig_factory):
    from station.firmware import protocol as wire

    rig = rig_factory()
    with serial.Serial(rig.path, timeout=0.2) as port:
        decoder = FrameDecoder()
        bad_crc = bytearray(encode_command("start"))
        bad_crc[-1] ^= 0xFF
        port.write(bytes(bad_crc))
        non_ascii = bytearray(wire.OVERHEAD + 2)
        non_ascii[2] = wire.T_PING
        non_ascii[4:6] = b"\xff\xfe"
        wire.seal(non_ascii, 2)
        port.write(bytes(non_ascii))
        refused = exchange(port, decoder, "ping", {"n": 1}, timeout_s=2.0)
        # the first answer to a ping is the refusal of the non-ASCII one
        assert isinstance(refused, ErrorNotice) and refused.code == "bad_frame"
        status = exchange(port, decoder, "status")
        assert status.fields["bad_frames"] == "1" and status.fields["streaming"] == "0"
