"""The wire fault layer of the virtual rig, and the ledger of what it did.

Faults are injected between the firmware's ``usb_cdc.data`` and the pseudo-terminal (and at
the emulated I2C bus and ADC inputs), never inside the firmware: the firmware under test is
the real one. A spec is a comma-separated list of ``key=value``::

    drop=0.01,corrupt=0.01,garbage=0.001,reset_at=5s

Per-frame probabilities: ``drop`` (sample frames), ``corrupt`` (any frame; one byte or two
adjacent bytes changed, a burst of at most 16 bits, which CRC-16 always detects), ``garbage``
(a burst of junk before a frame: boot banners, tracebacks, random bytes), ``stall`` (the link
holds for ``stall_s``). Per I2C transaction: ``i2c`` (the transaction fails with EIO).
Times on the rig's clock, seconds since the rig started, several joined with ``+``
(``reset_at=2s+5s``): ``reset_at`` (banner, firmware restart; sequence numbers restart),
``disconnect_at`` (the pty is closed; after ``down_s`` a new one appears at the same path and
the firmware boots again), ``stall_at`` (a stall of ``stall_s``), ``saturate_at`` (the force
input is driven past the supply rail for ``saturate_s``). Flags: ``no_adc=1`` (no ADS1115 on
the bus), ``no_pullups=1`` (I2C without pull-ups), ``foreign=repl|gps`` (the port is not a
station rig: a CircuitPython REPL console, or a GPS talking NMEA).

The ledger records a count per injected kind (``injected``) and every sample frame the
firmware sent (``frames``: seq, a0, a1, a2, contact, plus ``boot``, the firmware boot it
belongs to, and ``fate``: ``delivered``, ``dropped``, ``corrupt``, ``unread`` (still in the
pty when it closed) or ``overflow`` (given up after a second with nobody reading)).
"""

from __future__ import annotations

import json
import os
import random
import struct
import threading
from array import array
from collections import Counter
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from station.errors import UsageError
from station.firmware import protocol as wire

FOREIGN_KINDS = ("repl", "gps")
_PROBABILITIES = ("drop", "corrupt", "garbage", "stall", "i2c")
_DURATIONS = ("stall_s", "down_s", "saturate_s")
_TIMES = ("reset_at", "disconnect_at", "stall_at", "saturate_at")
_FLAGS = ("no_adc", "no_pullups")

BANNER = (
    b"\r\n[reset]\r\nAdafruit CircuitPython 9.2.1 on 2024-11-20; "
    b"Adafruit Trinket M0 with samd21e18\r\nAuto-reload is on. Simply save files over USB "
    b"to run them or enter REPL to disable.\r\ncode.py output:\r\n"
)
_GARBAGE_TEXTS = (
    b"Traceback (most recent call last):\r\n  File \"code.py\", line 3, in <module>\r\n"
    b"MemoryError: memory allocation failed, allocating 1024 bytes\r\n",
    b"\r\nsoft reboot\r\n",
    b"Code done running.\r\n\r\nPress any key to enter the REPL. Use CTRL-D to reload.\r\n",
    b"\x00\x00\x00\x00",
)


def _parse_seconds(text: str, key: str) -> float:
    t = text.strip().lower()
    scale = 1.0
    if t.endswith("ms"):
        t, scale = t[:-2], 0.001
    elif t.endswith("s"):
        t = t[:-1]
    try:
        value = float(t) * scale
    except ValueError:
        raise UsageError(f"fault {key}: {text!r} is not a time (e.g. 5s, 500ms)") from None
    if value < 0:
        raise UsageError(f"fault {key}: {text!r} must not be negative")
    return value


@dataclass(frozen=True)
class FaultPlan:
    """What to inject; :meth:`parse` reads the ``--faults`` spec."""

    drop: float = 0.0
    corrupt: float = 0.0
    garbage: float = 0.0
    stall: float = 0.0
    i2c: float = 0.0
    stall_s: float = 0.25
    down_s: float = 1.0
    saturate_s: float = 0.5
    reset_at: tuple[float, ...] = ()
    disconnect_at: tuple[float, ...] = ()
    stall_at: tuple[float, ...] = ()
    saturate_at: tuple[float, ...] = ()
    no_adc: bool = False
    no_pullups: bool = False
    foreign: str | None = None

    @classmethod
    def parse(cls, spec: str | None) -> "FaultPlan":
        if not spec or not spec.strip():
            return cls()
        values: dict[str, Any] = {}
        known = _PROBABILITIES + _DURATIONS + _TIMES + _FLAGS + ("foreign",)
        for item in spec.split(","):
            item = item.strip()
            if not item:
                continue
            key, eq, value = item.partition("=")
            key = key.strip()
            if key not in known:
                raise UsageError(f"unknown fault {key!r}; known: {', '.join(known)}")
            if not eq:
                if key in _FLAGS:
                    value = "1"
                else:
                    raise UsageError(f"fault {key!r} needs a value ({key}=...)")
            if key in _PROBABILITIES:
                try:
                    p = float(value)
                except ValueError:
                    raise UsageError(f"fault {key}: {value!r} is not a probability") from None
                if not 0.0 <= p <= 1.0:
                    raise UsageError(f"fault {key}: {value!r} must be between 0 and 1")
                values[key] = p
            elif key in _DURATIONS:
                values[key] = _parse_seconds(value, key)
            elif key in _TIMES:
                values[key] = tuple(sorted(_parse_seconds(v, key) for v in value.split("+")))
            elif key in _FLAGS:
                values[key] = value.strip().lower() not in ("0", "false", "no", "off")
            else:
                if value not in FOREIGN_KINDS:
                    raise UsageError(f"fault foreign: {value!r}; use one of {FOREIGN_KINDS}")
                values[key] = value
        return cls(**values)

    def to_spec(self) -> str:
        default = FaultPlan()
        parts = []
        for f in fields(self):
            value = getattr(self, f.name)
            if value == getattr(default, f.name):
                continue
            if isinstance(value, tuple):
                value = "+".join(f"{v:g}s" for v in value)
            elif isinstance(value, bool):
                value = int(value)
            elif f.name in _DURATIONS:
                value = f"{value:g}s"
            parts.append(f"{f.name}={value}")
        return ",".join(parts)

    @property
    def any(self) -> bool:
        return self != FaultPlan()


#: ``unread``: passed to the pty but still unread by the host when the pty closed (a
#: disconnect); ``overflow``: the rig gave up writing it because nobody read the pty.
FATES = ("delivered", "dropped", "corrupt", "unread", "overflow")


class Ledger:
    """What the virtual rig sent and injected; thread-safe; written as JSON on stop.

    Frames are kept compactly (28 bytes each) and at most ``max_frames`` of them (then
    ``frames_truncated`` is set), so a demo rig can run all day; ``record_frames=False``
    keeps only the counts.
    """

    _COLUMNS = ("seq", "a0", "a1", "a2", "contact", "boot", "fate")

    def __init__(
        self,
        plan: FaultPlan | None = None,
        seed: int | None = None,
        *,
        record_frames: bool = True,
        max_frames: int = 2_000_000,
    ) -> None:
        self.plan = plan or FaultPlan()
        self.seed = seed
        self.record_frames = record_frames
        self.max_frames = max_frames
        self._lock = threading.Lock()
        self.injected: Counter[str] = Counter()
        self._columns = {name: array("l") for name in self._COLUMNS}
        self.sent = 0
        self.delivered = 0
        self.frames_truncated = False
        self.boots = 0
        self.overflow_bytes = 0

    def inject(self, kind: str, count: int = 1) -> None:
        with self._lock:
            self.injected[kind] += count

    def frame(self, seq: int, a0: int, a1: int, a2: int, contact: int, fate: str) -> int:
        """Record one sample frame; returns its index in ``frames`` (-1 if not recorded)."""
        with self._lock:
            self.sent += 1
            self.delivered += fate == "delivered"
            if not self.record_frames:
                return -1
            if len(self._columns["seq"]) >= self.max_frames:
                self.frames_truncated = True
                return -1
            for name, value in zip(self._COLUMNS, (seq, a0, a1, a2, contact, self.boots, FATES.index(fate))):
                self._columns[name].append(value)
            return len(self._columns["seq"]) - 1

    def lost_after_delivery(self, indexes, fate: str) -> None:
        """Frames counted as delivered that never reached the host after all (``unread``,
        ``overflow``): the pty closed with them unread, or the rig gave up writing them."""
        code = FATES.index(fate)
        with self._lock:
            fates = self._columns["fate"]
            for i in indexes:
                if 0 <= i < len(fates) and fates[i] == 0:
                    fates[i] = code
                    self.delivered -= 1

    def boot(self) -> None:
        with self._lock:
            self.boots += 1

    @property
    def frames(self) -> list[dict[str, int | str]]:
        """Every recorded sample frame: seq, a0, a1, a2, contact, boot, fate."""
        with self._lock:
            columns = [list(self._columns[name]) for name in self._COLUMNS]
        return [
            {"seq": s, "a0": a0, "a1": a1, "a2": a2, "contact": c, "boot": b, "fate": FATES[f]}
            for s, a0, a1, a2, c, b, f in zip(*columns)
        ]

    def to_json_dict(self, *, with_frames: bool = True) -> dict[str, Any]:
        frames = self.frames if with_frames else []
        with self._lock:
            injected = {kind: self.injected.get(kind, 0) for kind in sorted(
                set(self.injected) | {"drop", "corrupt", "garbage", "stall", "reset",
                                      "disconnect", "i2c", "saturate"})}
            return {
                "version": 1,
                "spec": self.plan.to_spec(),
                "seed": self.seed,
                "boots": self.boots,
                "injected": injected,
                "sent": self.sent,
                "delivered": self.delivered,
                "frames_recorded": self.record_frames,
                "frames_truncated": self.frames_truncated,
                "overflow_bytes": self.overflow_bytes,
                "frames": frames,
            }

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write atomically (a reader never sees half a ledger), streaming the frames: two
        million of them as Python dicts would take most of a gigabyte."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        head = json.dumps(self.to_json_dict(with_frames=False))
        assert head.endswith('"frames": []}')
        template = '{"seq": %d, "a0": %d, "a1": %d, "a2": %d, "contact": %d, "boot": %d, "fate": "%s"}'
        with self._lock, open(tmp, "w") as fh:  # held: frames must not grow meanwhile
            columns = [self._columns[name] for name in self._COLUMNS]
            fh.write(head[: -len("[]}")] + "[")
            batch = []
            for k, (s, a0, a1, a2, c, b, f) in enumerate(zip(*columns)):
                batch.append(template % (s, a0, a1, a2, c, b, FATES[f]))
                if len(batch) == 10000:
                    fh.write((", " if k >= 10000 else "") + ", ".join(batch))
                    batch = []
            if batch:
                fh.write((", " if len(columns[0]) > len(batch) else "") + ", ".join(batch))
            fh.write("]}")
        os.replace(tmp, path)
        return path


_SAMPLE = struct.Struct(wire.SAMPLE_FORMAT)


class WireFaults:
    """Applies a :class:`FaultPlan` to the firmware's outgoing bytes, recording a ledger."""

    def __init__(self, plan: FaultPlan, ledger: Ledger, rng: random.Random) -> None:
        self.plan = plan
        self.ledger = ledger
        self.rng = rng
        self._lock = threading.Lock()
        self._pending = {
            "reset": list(plan.reset_at),
            "disconnect": list(plan.disconnect_at),
            "stall": list(plan.stall_at),
        }
        self._saturate = list(plan.saturate_at)
        self._saturating_until = -1.0

    # -- time-based events ---------------------------------------------------------------
    def schedule(self, kind: str, at_s: float) -> None:
        """One more timed event (``disconnect``, ``reset`` or ``stall``) at rig time ``at_s``:
        what a test does to unplug the rig at the moment it needs, not at a guessed time."""
        with self._lock:
            times = self._pending[kind]
            times.append(float(at_s))
            times.sort()

    def due(self, now_s: float) -> str | None:
        """The next timed event that is due (each fires once): reset, disconnect or stall."""
        with self._lock:
            for kind in ("disconnect", "reset", "stall"):
                times = self._pending[kind]
                if times and times[0] <= now_s:
                    times.pop(0)
                    self.ledger.inject(kind)
                    return kind
        return None

    # -- the wire ------------------------------------------------------------------------
    def transmit(self, data: bytes) -> tuple[bytes, float, list[tuple[int, int]]]:
        """The bytes that reach the pty for one firmware write, a stall to apply first, and
        for each delivered sample frame (its end offset in those bytes, its ledger index)."""
        plan = self.plan
        delivered: list[tuple[int, int]] = []
        rng = self.rng
        out = bytearray()
        stall_s = 0.0
        pos, end = 0, len(data)
        while pos < end:
            status, at, length = wire.scan(data, pos, end)
            if status != 1:
                out += data[pos:]  # not a whole frame: the firmware never does this
                break
            frame = bytearray(data[at : at + length])
            pos = at + length
            is_sample = frame[2] == wire.T_SAMPLE
            if plan.stall and rng.random() < plan.stall:
                self.ledger.inject("stall")
                stall_s += plan.stall_s
            if plan.garbage and rng.random() < plan.garbage:
                self.ledger.inject("garbage")
                out += self._junk()
            fate = "delivered"
            if is_sample and plan.drop and rng.random() < plan.drop:
                fate = "dropped"
                self.ledger.inject("drop")
            elif plan.corrupt and rng.random() < plan.corrupt:
                fate = "corrupt"
                self.ledger.inject("corrupt")
                self._corrupt(frame)
            index = -1
            if is_sample:
                seq, _ticks, a0, a1, a2, flags = _SAMPLE.unpack_from(data, at + wire.HEADER_LEN)
                index = self.ledger.frame(seq, a0, a1, a2, flags & wire.FLAG_CONTACT, fate)
            if fate != "dropped":
                out += frame
                if fate == "delivered" and index >= 0:
                    delivered.append((len(out), index))
        return bytes(out), stall_s, delivered

    def _junk(self) -> bytes:
        rng = self.rng
        if rng.random() < 0.5:
            return rng.choice(_GARBAGE_TEXTS)
        return bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 48)))

    def _corrupt(self, frame: bytearray) -> None:
        """Change one byte, or two adjacent bytes: a burst of at most 16 bits."""
        rng = self.rng
        i = rng.randrange(len(frame))
        frame[i] ^= rng.randint(1, 255)
        if i + 1 < len(frame) and rng.random() < 0.5:
            frame[i + 1] ^= rng.randint(1, 255)

    # -- the bus and the analog inputs ---------------------------------------------------
    def i2c_hook(self, address: int) -> None:
        if self.plan.i2c and self.rng.random() < self.plan.i2c:
            self.ledger.inject("i2c")
            raise OSError(5, "Input/output error")

    def adc_override(self, t_s: float, volts: tuple[float, ...]) -> tuple[float, ...]:
        with self._lock:
            while self._saturate and self._saturate[0] <= t_s:
                self._saturate.pop(0)
                self._saturating_until = t_s + self.plan.saturate_s
                self.ledger.inject("saturate")
            active = t_s < self._saturating_until
        if not active:
            return volts
        return (6.0,) + tuple(volts[1:])
