"""Framing and checksums as pure functions: the firmware's packers, the host's decoder."""

from __future__ import annotations

import binascii
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from station.acquire.protocol import (
    SAMPLE_DTYPE,
    BootNotice,
    ErrorNotice,
    FrameDecoder,
    Reply,
    encode_command,
)
from station.firmware import protocol as wire


def sample_frame(seq: int, ticks: int = 0, a0: int = 0, a1: int = 0, a2: int = 0, flags: int = 0) -> bytes:
    buf = wire.new_sample_buffer()
    n = wire.pack_sample(buf, seq, ticks, a0, a1, a2, flags)
    assert n == wire.SAMPLE_FRAME_LEN == len(buf)
    return bytes(buf)


def stream(n: int, start: int = 0) -> bytes:
    return b"".join(sample_frame(start + i, 10 * i, i - 500, 2 * i, 30000, i & 1) for i in range(n))


@given(st.binary(max_size=300))
def test_device_crc_equals_host_crc(data):
    assert wire.crc16(data) == binascii.crc_hqx(data, 0xFFFF)


def test_crc_check_value():
    # CRC-16/CCITT-FALSE of "123456789" is 0x29B1 (the catalogue check value).
    assert wire.crc16(b"123456789") == 0x29B1


def test_sample_roundtrip_with_extremes():
    frame = sample_frame(wire.SEQ_MODULUS - 1, wire.TICKS_MODULUS - 1, -32768, 32767, -1, 1)
    out = FrameDecoder().feed(frame)
    assert out.samples.dtype == SAMPLE_DTYPE
    assert out.samples.tolist() == [(wire.SEQ_MODULUS - 1, wire.TICKS_MODULUS - 1, -32768, 32767, -1, 1)]


def test_flags_other_than_contact_do_not_leak_into_contact():
    frame = sample_frame(1, flags=wire.FLAG_SUPPLY_FRESH)
    assert FrameDecoder().feed(frame).samples["contact"].tolist() == [0]


def test_text_frames_become_messages_in_order_with_sample_positions():
    data = (
        bytes(wire.pack_text(wire.T_BOOT, "fw=station-rig;proto=1"))
        + stream(2)
        + bytes(wire.pack_text(wire.T_ERROR, "code=i2c;msg=I2C error;count=3"))
        + stream(1, 2)
        + bytes(wire.pack_text(wire.T_STOP + wire.REPLY_OFFSET, "sent=3"))
        + bytes(wire.pack_text(wire.T_ERROR, "code=bad_config;msg=rate must be;cmd=C"))
    )
    out = FrameDecoder().feed(data)
    assert out.samples["seq"].tolist() == [0, 1, 2]
    boot, err, reply, refused = out.messages
    assert isinstance(boot, BootNotice) and boot.fields["fw"] == "station-rig" and boot.at_sample == 0
    assert isinstance(err, ErrorNotice) and err.code == "i2c" and err.command is None and err.at_sample == 2
    assert isinstance(reply, Reply) and reply.command == "stop" and reply.fields == {"sent": "3"}
    assert reply.at_sample == 3
    assert isinstance(refused, ErrorNotice) and refused.command == "configure"


def test_fields_roundtrip_and_semicolons_in_values():
    text = wire.encode_fields([("msg", "a;b"), ("n", 3)])
    assert wire.decode_fields(text) == {"msg": "a,b", "n": "3"}


def test_encode_command_is_a_valid_frame_for_the_device_scanner():
    frame = encode_command("configure", {"rate": 860, "gain": "2/3"})
    status, at, length = wire.scan(frame, 0, len(frame))
    assert (status, at, length) == (1, 0, len(frame))
    assert wire.decode_fields(frame[4:-2].decode()) == {"rate": "860", "gain": "2/3"}
    with pytest.raises(ValueError):
        encode_command("reboot")


def test_resync_after_banner_and_traceback_garbage():
    garbage = (
        b"Adafruit CircuitPython 9.2.1 on 2024-11-20; Adafruit Trinket M0\r\n"
        b"Traceback (most recent call last):\r\n  File \"code.py\"\r\n\xa5\xa5\x5a\x00"
    )
    data = stream(3) + garbage + stream(3, 3)
    decoder = FrameDecoder()
    out = decoder.feed(data)
    assert out.samples["seq"].tolist() == list(range(6))
    assert decoder.stats.garbage_bytes == len(garbage)
    assert decoder.stats.corrupt == 0


@pytest.mark.parametrize("chunk", [1, 2, 7, 20, 21, 22, 1000])
def test_frames_split_across_feeds(chunk):
    data = bytes(wire.pack_text(wire.T_BOOT, "fw=x")) + stream(50) + b"junk" + stream(5, 50)
    decoder = FrameDecoder()
    seqs: list[int] = []
    messages = 0
    for i in range(0, len(data), chunk):
        out = decoder.feed(data[i : i + chunk])
        seqs += out.samples["seq"].tolist()
        messages += len(out.messages)
    assert seqs == list(range(55))
    assert messages == 1
    assert decoder.stats.garbage_bytes == 4
    assert decoder.pending_bytes == 0


def test_corrupt_frame_is_counted_and_the_next_one_is_kept():
    frames = [bytearray(sample_frame(i, a0=i)) for i in range(3)]
    frames[1][10] ^= 0x40
    decoder = FrameDecoder()
    out = decoder.feed(b"".join(frames))
    assert out.samples["seq"].tolist() == [0, 2]
    assert decoder.stats.corrupt == 1


def test_a_corrupt_length_does_not_hold_back_a_later_reply():
    # A text frame whose length byte was hit claims more bytes than will ever come; the
    # reply after it must still be delivered, and the bad frame counted.
    bad = bytearray(wire.pack_text(wire.T_PING + wire.REPLY_OFFSET, "t=1"))
    bad[3] = 200
    good = bytes(wire.pack_text(wire.T_STOP + wire.REPLY_OFFSET, "sent=0"))
    decoder = FrameDecoder()
    out = decoder.feed(bytes(bad) + good)
    assert [m.command for m in out.messages] == ["stop"]
    assert decoder.stats.corrupt == 1


def _burst(frame: bytes, position: int, mask: int) -> bytes:
    """Flip the bits of ``mask`` (up to 16 bits) starting at byte ``position``."""
    out = bytearray(frame)
    out[position] ^= mask >> 8
    if position + 1 < len(out):
        out[position + 1] ^= mask & 0xFF
    return bytes(out)


@settings(max_examples=400, deadline=None)
@given(
    seq=st.integers(0, wire.SEQ_MODULUS - 1),
    a0=st.integers(-32768, 32767),
    position=st.integers(0, wire.SAMPLE_FRAME_LEN - 1),
    mask=st.integers(1, 0xFFFF),
)
def test_a_burst_of_up_to_16_bits_is_never_accepted(seq, a0, position, mask):
    good = sample_frame(seq, 1234, a0, 7, 8, 0)
    bad = _burst(good, position, mask)
    if bad == good:
        return
    decoder = FrameDecoder()
    out = decoder.feed(bad + sample_frame(seq + 1))
    accepted = out.samples.tolist()
    assert (seq, 1234, a0, 7, 8, 0) not in accepted
    assert accepted[-1][0] == seq + 1  # the decoder resynchronised on the next frame


@settings(max_examples=200, deadline=None)
@given(st.binary(min_size=0, max_size=400), st.integers(0, 2**32 - 1))
def test_random_garbage_interleaved_never_yields_foreign_samples(garbage, seed):
    rng = random.Random(seed)
    frames = [sample_frame(i, i, i, i, i, 0) for i in range(20)]
    cut = rng.randrange(len(garbage) + 1)
    data = b"".join(frames[:10]) + garbage[:cut] + b"".join(frames[10:]) + garbage[cut:]
    out = FrameDecoder().feed(data)
    expected = {(i, i, i, i, i, 0) for i in range(20)}
    # garbage may swallow a frame only by looking like its header; it never adds one
    assert set(out.samples.tolist()) <= expected
    assert len(out.samples) >= 18


def test_decoder_returns_empty_typed_arrays():
    out = FrameDecoder().feed(b"")
    assert out.samples.dtype == SAMPLE_DTYPE and len(out.samples) == 0 and out.messages == ()
    assert isinstance(FrameDecoder().feed(b"\xa5").samples, np.ndarray)
