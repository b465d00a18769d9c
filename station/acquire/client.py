"""The rig client: the station's commands over a :class:`~station.acquire.transport.Transport`.

``RigClient(open_transport(path))`` sends command frames and waits for their replies; sample
frames that arrive meanwhile are kept and returned by the next :meth:`RigClient.read`, so
nothing is lost while the client talks to the rig. Every command is idempotent on the
device, so a command whose reply was lost on the wire is simply sent again.

With ``auto_restart`` (the default), a firmware reboot in the middle of a stream (a
``BootNotice``: the board was reset, or unplugged and plugged back in) is answered by
configuring the rig as before and starting it again; the reboot is still visible to the
caller as the ``BootNotice`` in the block that :meth:`read` returns. A boot notice received
before the ``start`` reply (a rig just plugged in) is of the boot the handshake dealt with:
``start`` drops it, so it is neither a restart nor a reset in the stream.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any, Mapping

from station.acquire.protocol import (
    BootNotice,
    CommandEcho,
    Decoded,
    DecoderStats,
    ErrorNotice,
    FrameDecoder,
    Reply,
    encode_command,
    shift_message,
)
from station.acquire.transport import Transport, reopen_transport
from station.errors import (
    DeviceError, DisconnectedError, NotAStationRigError, ProtocolError, RigTimeoutError, StationError,
)
from station.firmware import protocol as wire

PROTOCOL_VERSION = wire.PROTOCOL_VERSION


@dataclass(frozen=True)
class AdcConfig:
    """How the rig's ADS1115 is set up (``rate_sps`` is the ADC data rate)."""

    rate_sps: int
    gain: str
    channels: str
    supply_every: int
    period_ms: int
    contact: bool

    @staticmethod
    def from_fields(fields: Mapping[str, str]) -> "AdcConfig":
        try:
            return AdcConfig(
                rate_sps=int(fields["rate"]),
                gain=fields["gain"],
                channels=fields["channels"],
                supply_every=int(fields["supply_every"]),
                period_ms=int(fields["period_ms"]),
                contact=fields.get("contact", "1") not in ("0", ""),
            )
        except (KeyError, ValueError) as exc:
            raise ProtocolError(f"the rig's configuration reply is incomplete: {dict(fields)}") from exc

    @property
    def full_scale_v(self) -> float:
        return wire.GAIN_FULL_SCALE_V[wire.GAIN_NAMES.index(self.gain)]


@dataclass(frozen=True)
class DeviceIdentity:
    """What the rig says it is (``station probe`` prints :meth:`to_json_dict`)."""

    firmware: str
    firmware_version: str
    protocol_version: int
    board: str
    adc: str
    adc_address: str
    config: AdcConfig
    port: str = ""
    fields: Mapping[str, str] = field(default_factory=dict)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "port": self.port,
            "firmware": self.firmware,
            "firmware_version": self.firmware_version,
            "protocol_version": self.protocol_version,
            "board": self.board,
            "adc": {"chip": self.adc, "address": self.adc_address,
                    "rate_sps": self.config.rate_sps, "gain": self.config.gain,
                    "full_scale_v": self.config.full_scale_v,
                    "channels": self.config.channels,
                    "supply_every": self.config.supply_every,
                    "period_ms": self.config.period_ms},
            "contact": self.config.contact,
        }


@dataclass(frozen=True)
class DeviceStatus:
    """The rig's counters (``sent``: sample frames in the current/last stream)."""

    streaming: bool
    sent: int
    total: int
    i2c_errors: int
    sat_events: int
    bad_frames: int
    adc: str
    uptime_ms: int
    rate_sps: float
    mem_free: int

    @staticmethod
    def from_fields(fields: Mapping[str, str]) -> "DeviceStatus":
        try:
            return DeviceStatus(
                streaming=fields["streaming"] == "1",
                sent=int(fields["sent"]),
                total=int(fields["total"]),
                i2c_errors=int(fields["i2c_errors"]),
                sat_events=int(fields["sat_events"]),
                bad_frames=int(fields["bad_frames"]),
                adc=fields["adc"],
                uptime_ms=int(fields["uptime_ms"]),
                rate_sps=float(fields["rate_sps"]),
                mem_free=int(fields["mem_free"]),
            )
        except (KeyError, ValueError) as exc:
            raise ProtocolError(f"the rig's status reply is incomplete: {dict(fields)}") from exc


def _at_start(messages, n_samples_dropped: int):
    """Messages of a block whose samples were dropped: all now come before sample 0."""
    return tuple(shift_message(m, -min(m.at_sample, n_samples_dropped)) for m in messages)


def _not_boots(messages):
    return tuple(m for m in messages if not isinstance(m, BootNotice))


def _printable(data: bytes, limit: int = 60) -> str:
    text = "".join(chr(b) if 32 <= b < 127 else " " for b in data)
    return " ".join(text.split())[:limit]


class RigClient:
    """Commands and streaming for one rig. Not thread-safe: use it from one thread."""

    def __init__(
        self,
        transport: Transport,
        *,
        reply_timeout_s: float = 1.0,
        retries: int = 2,
        auto_restart: bool = True,
    ) -> None:
        self.transport = transport
        self.reply_timeout_s = reply_timeout_s
        self.retries = retries
        self.auto_restart = auto_restart
        self.decoder = FrameDecoder()
        # blocks received while waiting for replies, with "was the rig streaming then?"
        self._pending: list[tuple[Decoded, bool]] = []
        self._seen = bytearray()  # the first bytes received, to name a foreign device
        self._settings: dict[str, Any] = {}
        self.streaming = False
        self.identity: DeviceIdentity | None = None
        #: replies to ``start`` seen by read() after an automatic restart
        self.restarts = 0
        #: samples of an earlier stream that arrived before a ``start`` reply (discarded)
        self.stale_samples = 0

    @property
    def stats(self) -> DecoderStats:
        return self.decoder.stats

    # -- low level -----------------------------------------------------------------------
    def _receive(self, timeout_s: float) -> Decoded:
        data = self.transport.read(timeout_s)
        if not data:
            return Decoded()
        if len(self._seen) < 256:
            self._seen += data[: 256 - len(self._seen)]
        return self.decoder.feed(data)

    def command(self, name: str, fields: Mapping[str, Any] | None = None, *,
                begins_stream: bool = False) -> Reply:
        """Send one command and return its reply; raise on a device error or no answer.

        ``begins_stream`` (``start`` uses it): the reply begins a stream. What was received
        before it belongs to the handshake: its samples are of an earlier stream (a session
        that ended without ``stop``, e.g. a killed program) and are discarded (counted in
        :attr:`stale_samples`), and so are its boot notices (the boot the handshake set up,
        not a reset); a boot notice after the reply is a reset in the new stream.
        """
        frame = encode_command(name, fields)
        echoes = 0
        for _attempt in range(self.retries + 1):
            self.transport.write(frame)
            deadline = time.monotonic() + self.reply_timeout_s
            while True:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    break
                block = self._receive(remaining)
                found: Reply | ErrorNotice | None = None
                keep = []
                before_reply = 0  # how many of keep came before the reply
                for message in block.messages:
                    if found is None and isinstance(message, Reply) and message.command == name:
                        found, before_reply = message, len(keep)
                        continue
                    if (found is None and isinstance(message, ErrorNotice)
                            and message.command == name):
                        found = message
                        continue
                    if isinstance(message, CommandEcho):
                        echoes += 1
                    keep.append(message)
                if begins_stream and isinstance(found, Reply):
                    self._begin_stream(block, found, keep[:before_reply], keep[before_reply:])
                elif len(block.samples) or keep:
                    self._pending.append((Decoded(block.samples, tuple(keep)), self.streaming))
                if isinstance(found, ErrorNotice):
                    raise DeviceError(f"the rig refused {name}: {found.message} ({found.code})")
                if found is not None:
                    return found
            if echoes:
                break  # something echoes our frames back: retrying will not help
        raise self._no_answer(name, echoes)

    def _begin_stream(self, block: Decoded, reply: Reply, before: list, after: list) -> None:
        """Keep of the handshake only what is not stale (see :meth:`command`), and mark what
        follows the reply as received while streaming."""
        cut = reply.at_sample
        self.stale_samples += cut + sum(len(p.samples) for p, _ in self._pending)
        pending = [(Decoded(messages=_at_start(_not_boots(p.messages), len(p.samples))), s)
                   for p, s in self._pending]
        pending.append((Decoded(messages=_at_start(_not_boots(before), cut)), self.streaming))
        pending.append((Decoded(block.samples[cut:], tuple(shift_message(m, -cut) for m in after)),
                        True))
        self._pending = [(p, s) for p, s in pending if len(p.samples) or p.messages]

    def _no_answer(self, name: str, echoes: int) -> StationError:
        port = self.transport.name
        seen = bytes(self._seen)
        stats = self.decoder.stats
        if not echoes and stats.corrupt and stats.frames == 0:
            return ProtocolError(
                f"the device on {port} sends station frames, but all {stats.corrupt} arrived "
                "damaged (bad checksum): check the cable and the port"
            )
        if echoes or (seen and stats.frames == 0):
            text = _printable(seen)
            hint = ""
            if ">>>" in text or "CircuitPython" in text:
                hint = "; this looks like the CircuitPython console (REPL): use the board's other (data) port"
            elif echoes:
                hint = ("; it echoes what it is sent (a terminal, or the CircuitPython console: "
                        "use the board's other (data) port)")
            what = f"answered {text!r}" if text else "answered with bytes that are not station frames"
            return NotAStationRigError(f"the device on {port} is not a station rig: it {what}{hint}")
        return RigTimeoutError(
            f"no answer to {name} from {port} within {self.reply_timeout_s:g} s "
            f"(tried {self.retries + 1} times); is the rig firmware installed and running?"
        )

    # -- commands ------------------------------------------------------------------------
    def identify(self) -> DeviceIdentity:
        """Who is there; NotAStationRigError if not a station rig, ProtocolError if too new/old."""
        reply = self.command("identify")
        f = reply.fields
        if f.get("fw") != wire.FIRMWARE_NAME:
            raise NotAStationRigError(
                f"the device on {self.transport.name} answered as {f.get('fw')!r}, not {wire.FIRMWARE_NAME!r}"
            )
        try:
            proto = int(f.get("proto", ""))
        except ValueError:
            raise ProtocolError(f"the rig reports an unreadable protocol version {f.get('proto')!r}") from None
        if proto != PROTOCOL_VERSION:
            raise ProtocolError(
                f"the rig speaks protocol version {proto}, this station speaks {PROTOCOL_VERSION}: "
                f"{'update the station' if proto > PROTOCOL_VERSION else 'run station firmware install'}"
            )
        self.identity = DeviceIdentity(
            firmware=f["fw"],
            firmware_version=f.get("ver", "?"),
            protocol_version=proto,
            board=f.get("board", "?"),
            adc=f.get("adc", "?"),
            adc_address=f.get("addr", "?"),
            config=AdcConfig.from_fields(f),
            port=self.transport.name,
            fields=f,
        )
        return self.identity

    def configure(
        self,
        *,
        rate_sps: int | None = None,
        gain: str | float | None = None,
        channels: str | None = None,
        contact: bool | None = None,
        supply_every: int | None = None,
        period_ms: int | None = None,
    ) -> AdcConfig:
        """Set the ADC data rate (8..860 SPS), gain ("2/3", 1, 2...), channels ("012",
        "01", "0"), contact input, pot-supply decimation and frame period (0 = free run)."""
        settings: dict[str, Any] = {}
        if rate_sps is not None:
            settings["rate"] = int(rate_sps)
        if gain is not None:
            settings["gain"] = "2/3" if isinstance(gain, float) and abs(gain - 2 / 3) < 1e-6 else str(gain)
        if channels is not None:
            settings["channels"] = channels
        if contact is not None:
            settings["contact"] = 1 if contact else 0
        if supply_every is not None:
            settings["supply_every"] = int(supply_every)
        if period_ms is not None:
            settings["period_ms"] = int(period_ms)
        reply = self.command("configure", settings)
        self._settings.update(settings)
        return AdcConfig.from_fields(reply.fields)

    def start(self) -> None:
        """Start streaming; sequence numbers start at 0. Samples still arriving from an
        earlier stream, before the rig's reply, are discarded (:attr:`stale_samples`), and so
        are boot notices received before it: the handshake (identify, configure, start) has
        dealt with that boot, so :meth:`read` does not take it for a reset in the stream."""
        self.command("start", begins_stream=True)
        self.streaming = True

    def stop(self) -> int:
        """Stop streaming; returns how many sample frames the rig sent in the stream."""
        reply = self.command("stop")
        self.streaming = False
        return int(reply.fields.get("sent", "0"))

    def status(self) -> DeviceStatus:
        return DeviceStatus.from_fields(self.command("status").fields)

    def ping(self) -> float:
        """Round-trip time in seconds."""
        t0 = time.monotonic()
        self.command("ping", {"n": 1})
        return time.monotonic() - t0

    # -- streaming -----------------------------------------------------------------------
    def read(self, timeout_s: float = 0.1) -> Decoded:
        """Samples and messages received so far, waiting up to ``timeout_s`` if there are none."""
        parts = self._pending
        self._pending = []
        if not parts:
            parts = [(self._receive(timeout_s), self.streaming)]
        block = Decoded.concat([part for part, _ in parts])
        rebooted = any(
            isinstance(m, BootNotice) for part, streaming in parts if streaming for m in part.messages
        )
        if self.auto_restart and self.streaming and rebooted:
            self._restart_after_boot()
            block = Decoded.concat([block] + [part for part, _ in self._pending])
            self._pending = []
        return block

    def _restart_after_boot(self) -> None:
        if self._settings:
            self.command("configure", self._settings)
        self.command("start")
        self.restarts += 1

    def reconnect(self, timeout_s: float = 10.0, *, stop: threading.Event | None = None) -> DeviceIdentity:
        """After a DisconnectedError: wait for the port to come back, identify, and resume
        streaming if it was on (the rig rebooted, so its sequence starts again at 0).
        ``stop`` (a :class:`threading.Event`, set by the thread that wants the client back)
        ends the wait with a DisconnectedError."""
        self.transport = reopen_transport(self.transport, timeout_s=timeout_s, stop=stop)
        if stop is not None and stop.is_set():
            raise DisconnectedError(f"stopped before the rig on {self.transport.name} was identified")
        identity = self.identify()
        booted = any(isinstance(m, BootNotice) for part, _ in self._pending for m in part.messages)
        if self.streaming and not booted:
            self._restart_after_boot()  # else read() restarts it when it returns the BootNotice
        return identity

    def close(self) -> None:
        if self.streaming:
            try:
                self.stop()
            except DeviceError:
                pass
            except Exception:  # noqa: BLE001 - closing must not fail because the port is gone
                pass
        self.transport.close()

    def __enter__(self) -> "RigClient":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
