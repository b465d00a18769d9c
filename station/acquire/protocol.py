"""Host side of the wire protocol: bytes in, samples and messages out (no I/O).

The frame format itself is defined once, in :mod:`station.firmware.protocol` (the module
that also runs on the board); this module decodes it in batches with NumPy so the host
keeps up with any rate the rig can send:

1. find every sync pair in the buffered bytes with one vectorised comparison,
2. walk the candidates, checking header and CRC (``binascii.crc_hqx``, in C),
3. build the structured sample array with one fancy-indexing gather.

Corrupt frames (bad CRC) are counted and dropped, bytes outside valid frames (banners,
tracebacks, corrupt frames) are counted as garbage, and a frame split across two ``feed``
calls is completed on the next one.
"""

from __future__ import annotations

import binascii
from dataclasses import dataclass, field
from typing import Mapping, Sequence, Union

import numpy as np

from station.firmware import protocol as wire

#: One accepted sample, as stored and passed around on the host.
SAMPLE_DTYPE = np.dtype(
    [
        ("seq", "<u4"),
        ("ticks_ms", "<u4"),
        ("a0", "<i2"),
        ("a1", "<i2"),
        ("a2", "<i2"),
        ("contact", "u1"),
    ]
)

#: A sample frame exactly as it is on the wire.
_WIRE_SAMPLE = np.dtype(
    [
        ("sync", "<u2"),
        ("type", "u1"),
        ("len", "u1"),
        ("seq", "<u4"),
        ("ticks_ms", "<u4"),
        ("a0", "<i2"),
        ("a1", "<i2"),
        ("a2", "<i2"),
        ("flags", "u1"),
        ("crc", ">u2"),
    ]
)
assert _WIRE_SAMPLE.itemsize == wire.SAMPLE_FRAME_LEN

_FRAME_OFFSETS = np.arange(wire.SAMPLE_FRAME_LEN, dtype=np.intp)

COMMAND_NAMES: dict[int, str] = {
    wire.T_IDENTIFY: "identify",
    wire.T_CONFIGURE: "configure",
    wire.T_START: "start",
    wire.T_STOP: "stop",
    wire.T_STATUS: "status",
    wire.T_PING: "ping",
}
COMMAND_TYPES: dict[str, int] = {name: code for code, name in COMMAND_NAMES.items()}
_KNOWN_TYPES = frozenset(wire.KNOWN_TYPES)


@dataclass(frozen=True)
class Reply:
    """The device's answer to a command (``command`` is e.g. ``"identify"``)."""

    command: str
    fields: Mapping[str, str]
    #: number of samples of the same :class:`Decoded` that came before this frame
    at_sample: int = 0


@dataclass(frozen=True)
class BootNotice:
    """The firmware (re)started: sequence numbers restart and streaming is off."""

    fields: Mapping[str, str]
    at_sample: int = 0


@dataclass(frozen=True)
class ErrorNotice:
    """An error frame: a device problem (``i2c``, ``saturated``, ...) or a refused command."""

    code: str
    message: str
    #: the command that was refused, or None for a device problem
    command: str | None
    fields: Mapping[str, str]
    at_sample: int = 0


@dataclass(frozen=True)
class CommandEcho:
    """A command frame seen on the wire (only a loopback or a misbehaving device sends these)."""

    command: str
    fields: Mapping[str, str]
    at_sample: int = 0


Message = Union[Reply, BootNotice, ErrorNotice, CommandEcho]


def _empty_samples() -> np.ndarray:
    return np.empty(0, dtype=SAMPLE_DTYPE)


@dataclass(frozen=True)
class Decoded:
    """What one ``feed`` (or one ``RigClient.read``) produced, in wire order."""

    samples: np.ndarray = field(default_factory=_empty_samples)
    messages: tuple[Message, ...] = ()

    def __len__(self) -> int:
        return len(self.samples)

    @staticmethod
    def concat(parts: Sequence["Decoded"]) -> "Decoded":
        """Join blocks, shifting each message's ``at_sample`` to the joined array."""
        if not parts:
            return Decoded()
        if len(parts) == 1:
            return parts[0]
        messages: list[Message] = []
        offset = 0
        for part in parts:
            for message in part.messages:
                messages.append(shift_message(message, offset))
            offset += len(part.samples)
        samples = np.concatenate([p.samples for p in parts]) if offset else _empty_samples()
        return Decoded(samples=samples, messages=tuple(messages))


def shift_message(message: Message, offset: int) -> Message:
    """The same message with ``at_sample`` moved by ``offset`` (blocks joined or cut)."""
    if offset == 0:
        return message
    return type(message)(**{**message.__dict__, "at_sample": message.at_sample + offset})


@dataclass(frozen=True)
class DecoderStats:
    """Running totals of a :class:`FrameDecoder`."""

    frames: int = 0
    samples: int = 0
    corrupt: int = 0
    garbage_bytes: int = 0


def encode_command(command: str, fields: Mapping[str, object] | None = None) -> bytes:
    """The frame of one host command, e.g. ``encode_command("configure", {"rate": 860})``."""
    try:
        code = COMMAND_TYPES[command]
    except KeyError:
        raise ValueError(f"unknown command {command!r}; known: {', '.join(COMMAND_TYPES)}")
    text = wire.encode_fields(list((fields or {}).items()))
    return bytes(wire.pack_text(code, text))


def _message(frame_type: int, payload: bytes, at_sample: int) -> Message:
    fields = wire.decode_fields(payload.decode("ascii", errors="replace"))
    if frame_type == wire.T_BOOT:
        return BootNotice(fields=fields, at_sample=at_sample)
    if frame_type == wire.T_ERROR:
        cmd = fields.get("cmd")
        command = COMMAND_NAMES.get(ord(cmd), cmd) if cmd and len(cmd) == 1 else cmd
        return ErrorNotice(
            code=fields.get("code", "unknown"),
            message=fields.get("msg", ""),
            command=command or None,
            fields=fields,
            at_sample=at_sample,
        )
    if frame_type in COMMAND_NAMES:
        return CommandEcho(COMMAND_NAMES[frame_type], fields, at_sample)
    return Reply(COMMAND_NAMES[frame_type - wire.REPLY_OFFSET], fields, at_sample)


class FrameDecoder:
    """Incremental decoder: ``feed(bytes) -> Decoded``; keeps partial frames between calls."""

    def __init__(self) -> None:
        self._buf = bytearray()
        self._frames = 0
        self._samples = 0
        self._corrupt = 0
        self._garbage = 0

    @property
    def stats(self) -> DecoderStats:
        return DecoderStats(self._frames, self._samples, self._corrupt, self._garbage)

    @property
    def pending_bytes(self) -> int:
        """Bytes held back because they may start a frame not yet complete."""
        return len(self._buf)

    def feed(self, data: bytes) -> Decoded:
        buf = self._buf
        buf += data
        n = len(buf)
        if n < wire.OVERHEAD:
            return Decoded()
        arr = np.frombuffer(buf, dtype=np.uint8)
        starts = np.flatnonzero((arr[:-1] == wire.SYNC0) & (arr[1:] == wire.SYNC1)).tolist()
        del arr  # release the export so the bytearray can be resized below

        crc_hqx = binascii.crc_hqx
        known = _KNOWN_TYPES
        t_sample = wire.T_SAMPLE
        sample_len = wire.SAMPLE_PAYLOAD_LEN
        max_payload = wire.MAX_PAYLOAD
        sample_offsets: list[int] = []
        messages: list[Message] = []
        pos = 0  # everything before pos is consumed (accepted or discarded)
        pending = -1  # first candidate still waiting for more bytes
        corrupt = 0
        garbage = 0
        view = memoryview(buf)
        try:
            for c in starts:
                if c < pos:
                    continue  # inside a frame already accepted
                if n - c < wire.HEADER_LEN:
                    if pending < 0:
                        pending = c
                    break
                frame_type = buf[c + 2]
                payload_len = buf[c + 3]
                if (
                    frame_type not in known
                    or payload_len > max_payload
                    or (frame_type == t_sample and payload_len != sample_len)
                ):
                    continue  # a sync pair inside garbage, not a frame
                end = c + wire.OVERHEAD + payload_len
                if end > n:
                    if pending < 0:
                        pending = c
                    continue
                if crc_hqx(view[c + 2 : end - 2], 0xFFFF) != (buf[end - 2] << 8 | buf[end - 1]):
                    corrupt += 1
                    continue
                if pending >= 0:
                    # A complete frame after an incomplete one: the incomplete candidate
                    # had a corrupt header (it claimed bytes that hold a later frame).
                    if c < pending + wire.OVERHEAD + buf[pending + 3]:
                        corrupt += 1
                    pending = -1
                garbage += c - pos
                pos = end
                if frame_type == t_sample:
                    sample_offsets.append(c)
                else:
                    messages.append(
                        _message(frame_type, bytes(view[c + 4 : end - 2]), len(sample_offsets))
                    )
        finally:
            view.release()

        if pending >= 0:
            keep_from = pending
        elif pos < n and buf[n - 1] == wire.SYNC0:
            keep_from = n - 1
        else:
            keep_from = n
        if keep_from > pos:
            garbage += keep_from - pos
            pos = keep_from

        samples = self._gather(buf, sample_offsets)
        del buf[:pos]
        self._frames += len(sample_offsets) + len(messages)
        self._samples += len(sample_offsets)
        self._corrupt += corrupt
        self._garbage += garbage
        return Decoded(samples=samples, messages=tuple(messages))

    @staticmethod
    def _gather(buf: bytearray, offsets: list[int]) -> np.ndarray:
        if not offsets:
            return _empty_samples()
        raw = np.frombuffer(buf, dtype=np.uint8)
        starts = np.asarray(offsets, dtype=np.intp)
        frames = raw[starts[:, None] + _FRAME_OFFSETS].reshape(-1).view(_WIRE_SAMPLE)
        out = np.empty(len(starts), dtype=SAMPLE_DTYPE)
        for name in ("seq", "ticks_ms", "a0", "a1", "a2"):
            out[name] = frames[name]
        out["contact"] = frames["flags"] & wire.FLAG_CONTACT
        return out


@dataclass(frozen=True)
class SequenceStats:
    """Totals of a :class:`SequenceTracker` (counts of samples, not of frames)."""

    received: int = 0
    gaps: int = 0
    missing: int = 0
    resets: int = 0
    duplicates: int = 0


@dataclass(frozen=True)
class TrackedBlock:
    """A block of samples with unwrapped counters.

    ``seq`` and ``ticks_ms`` are unwrapped (int64) within a stream; ``stream`` numbers the
    streams seen so far (0 for the first; a new ``start`` or a firmware reboot begins one).
    """

    seq: np.ndarray
    ticks_ms: np.ndarray
    stream: np.ndarray
    gaps: int
    missing: int
    resets: int


class SequenceTracker:
    """Unwraps sequence numbers and device ticks; counts gaps, missing samples and resets.

    Pure bookkeeping, no I/O. A stream starts at seq 0 (the firmware restarts its sequence on
    every ``start``), so samples lost before the first received one are counted too. Call
    :meth:`restart` when a new stream starts (a ``start`` reply or a :class:`BootNotice`);
    a sequence that jumps backwards is also taken as a restart. :meth:`finish` with the
    device's count of frames sent counts samples lost at the end of a stream.
    """

    def __init__(self, *, first_seq: int | None = 0) -> None:
        self._first_seq = first_seq
        self._last_seq = -1  # unwrapped, -1 = no sample yet in this stream
        self._last_ticks = -1
        self._stream = 0
        self._started = False
        self._received = 0
        self._gaps = 0
        self._missing = 0
        self._resets = 0
        self._duplicates = 0

    @property
    def stats(self) -> SequenceStats:
        return SequenceStats(
            self._received, self._gaps, self._missing, self._resets, self._duplicates
        )

    @property
    def last_seq(self) -> int:
        """The last unwrapped sequence number of the current stream (-1 if none)."""
        return self._last_seq

    def restart(self, *, reset: bool = False) -> None:
        """A new stream begins (a new ``start``, or ``reset=True``: the firmware rebooted).

        Its sequence numbers begin again at 0; ``stream`` in later blocks counts up. A reboot
        before the first sample (the boot notice of a rig just plugged in) is not counted.
        """
        if reset and self._received:
            self._resets += 1
        if self._started:
            self._stream += 1
            self._started = False
        self._last_seq = -1
        self._last_ticks = -1

    def finish(self, frames_sent: int) -> int:
        """The device says it sent ``frames_sent`` frames in this stream; count the tail lost."""
        tail = max(0, frames_sent - 1 - self._last_seq)
        if tail:
            self._missing += tail
            self._gaps += 1
        return tail

    def update(self, samples: np.ndarray, resets_at: Sequence[int] = ()) -> TrackedBlock:
        """Track one block; ``resets_at``: sample indices before which the firmware rebooted
        (the ``at_sample`` of each :class:`BootNotice` of the same block)."""
        n = len(samples)
        seq_out = np.empty(n, dtype=np.int64)
        ticks_out = np.empty(n, dtype=np.int64)
        stream_out = np.empty(n, dtype=np.int64)
        reset_set = {int(i) for i in resets_at}
        cuts = sorted({i for i in reset_set if 0 <= i <= n} | {0, n})
        before = (self._gaps, self._missing, self._resets)
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            if lo in reset_set:
                self.restart(reset=True)
            if hi > lo:
                self._track(samples[lo:hi], seq_out[lo:hi], ticks_out[lo:hi], stream_out[lo:hi])
        if n in reset_set and n > 0:
            self.restart(reset=True)
        elif n == 0 and reset_set:
            for _ in reset_set:
                self.restart(reset=True)
        return TrackedBlock(
            seq_out,
            ticks_out,
            stream_out,
            gaps=self._gaps - before[0],
            missing=self._missing - before[1],
            resets=self._resets - before[2],
        )

    def _track(self, block: np.ndarray, seq_out, ticks_out, stream_out) -> None:
        modulus = wire.SEQ_MODULUS
        half = modulus // 2
        raw = block["seq"].astype(np.int64)
        # Split where the sequence jumps backwards: the firmware restarted unseen.
        if self._last_seq >= 0:
            prev_raw = self._last_seq % modulus
            first_delta = (raw[0] - prev_raw) % modulus
            if first_delta >= half:
                self.restart(reset=True)
        deltas = np.diff(raw) % modulus
        backward = np.flatnonzero(deltas >= half) + 1
        pieces = np.split(np.arange(len(raw)), backward)
        for k, piece in enumerate(pieces):
            if k > 0:
                self.restart(reset=True)
            self._track_stream(block[piece], seq_out[piece[0] : piece[-1] + 1],
                               ticks_out[piece[0] : piece[-1] + 1],
                               stream_out[piece[0] : piece[-1] + 1])

    def _track_stream(self, block: np.ndarray, seq_out, ticks_out, stream_out) -> None:
        """Samples of one stream in which seq never goes backwards."""
        modulus = wire.SEQ_MODULUS
        raw = block["seq"].astype(np.int64)
        if self._last_seq < 0:
            start = raw[0] if self._first_seq is None else self._first_seq
            prev = start - 1
        else:
            prev = self._last_seq
        steps = np.diff(np.concatenate(([prev % modulus], raw))) % modulus
        if self._last_seq < 0 and self._first_seq is not None:
            steps[0] = raw[0] - (self._first_seq - 1)
        unwrapped = prev + np.cumsum(steps)
        duplicate = steps == 0
        lost = steps[~duplicate] - 1
        self._missing += int(lost.sum())
        self._gaps += int(np.count_nonzero(lost))
        self._duplicates += int(np.count_nonzero(duplicate))
        self._received += len(raw)
        self._last_seq = int(unwrapped[-1])
        self._started = True
        seq_out[:] = unwrapped

        tmod = wire.TICKS_MODULUS
        traw = block["ticks_ms"].astype(np.int64)
        tprev = traw[0] if self._last_ticks < 0 else self._last_ticks
        tsteps = np.diff(np.concatenate(([tprev % tmod], traw))) % tmod
        tun = tprev + np.cumsum(tsteps)
        self._last_ticks = int(tun[-1])
        ticks_out[:] = tun
        stream_out[:] = self._stream
