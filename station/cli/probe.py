"""``station probe``: identify a rig and, with ``--samples``, check its stream.

Prints the identity as JSON; with ``--samples N`` it streams N samples and prints a JSON
summary (received, corrupt, gaps, missing, resets, rate_sps...); ``--dump FILE`` writes the
accepted samples as CSV. A device that is not a station rig is refused in one line.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from collections import Counter
from pathlib import Path

import numpy as np

from station.errors import DisconnectedError, RigTimeoutError, StationError, UsageError
from station.firmware.protocol import RATES_SPS


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("port", nargs="?", help="serial port or pyserial URL (default: find the rig on USB)")
    parser.add_argument("--samples", type=int, default=0, metavar="N", help="stream N samples and summarize")
    parser.add_argument("--dump", metavar="FILE", help="write the accepted samples as CSV (with --samples)")
    parser.add_argument("--rate", type=int, default=None, metavar="SPS", help="ADC data rate (8..860)")
    parser.add_argument("--timeout", type=float, default=5.0, metavar="S",
                        help="give up when no sample arrives for S seconds (default 5)")


def run(args: argparse.Namespace) -> int:
    from station.acquire.client import RigClient
    from station.acquire.discovery import discover_rig
    from station.acquire.transport import open_transport

    if args.samples < 0:
        raise UsageError(f"--samples must be positive, got {args.samples}")
    if args.rate is not None and args.rate not in RATES_SPS:
        raise UsageError(f"--rate must be one of {', '.join(map(str, RATES_SPS))} SPS, got {args.rate}")
    if not 0 < args.timeout < math.inf:
        raise UsageError(f"--timeout must be a positive number of seconds, got {args.timeout:g}")
    if args.dump and not args.samples:
        raise UsageError("--dump needs --samples N")
    if args.dump and not Path(args.dump).resolve().parent.is_dir():
        raise UsageError(f"--dump: folder of {args.dump} does not exist")
    if args.dump and Path(args.dump).is_dir():
        raise UsageError(f"--dump: {args.dump} is a folder; give a file name")
    port = args.port or discover_rig()
    client = RigClient(open_transport(port))
    try:
        identity = client.identify()
        print(json.dumps(identity.to_json_dict()), flush=True)
        if args.samples:
            summary, failure = _stream(client, args)
            print(json.dumps(summary), flush=True)
            if failure is not None:
                raise failure  # after the summary and the dump of what did arrive
    finally:
        client.close()
    return 0


def _stream(client, args: argparse.Namespace) -> dict:
    from station.acquire.protocol import BootNotice, ErrorNotice, SequenceTracker

    if args.rate is not None:
        client.configure(rate_sps=args.rate)
    tracker = SequenceTracker()
    blocks = []
    errors: Counter[str] = Counter()
    reconnects = 0
    received = 0
    client.start()
    t0 = time.monotonic()
    last_data = t0
    failure: BaseException | None = None
    try:
        while received < args.samples:
            try:
                block = client.read(0.2)
            except DisconnectedError:
                client.reconnect(timeout_s=args.timeout)
                reconnects += 1
                continue
            now = time.monotonic()
            resets_at = [m.at_sample for m in block.messages if isinstance(m, BootNotice)]
            for m in block.messages:
                if isinstance(m, ErrorNotice):
                    errors[m.code] += 1
            if len(block.samples) or resets_at:
                tracked = tracker.update(block.samples, resets_at)
                if len(block.samples):
                    blocks.append((block.samples, tracked.stream))
                    received += len(block.samples)
                    last_data = now
            if now - last_data > args.timeout:
                raise RigTimeoutError(
                    f"no samples for {args.timeout:g} s after {received} of {args.samples}"
                )
    except (StationError, KeyboardInterrupt) as exc:
        failure = exc  # the rig went away, or Ctrl-C: still report and dump what arrived
    elapsed = time.monotonic() - t0
    sent = None
    try:
        sent = client.stop()
        tail = client.read(0.05)  # samples that were on the wire before the stop reply
        if len(tail.samples):
            tracked = tracker.update(tail.samples)
            blocks.append((tail.samples, tracked.stream))
        tracker.finish(sent)
    except StationError:
        if failure is None:
            raise
        # the rig is gone: the frames it sent after the last one received stay uncounted
    stats = tracker.stats
    samples = np.concatenate([b for b, _ in blocks]) if blocks else np.empty(0)
    streams = np.concatenate([s for _, s in blocks]) if blocks else np.empty(0, dtype=np.int64)
    if args.dump:
        _dump(Path(args.dump), samples, streams)
    device_rate = 0.0
    if len(samples) > 1:
        span_ms = (int(samples["ticks_ms"][-1]) - int(samples["ticks_ms"][0])) % (1 << 29)
        if span_ms:
            device_rate = (len(samples) - 1 + stats.missing) * 1000.0 / span_ms if stats.resets == 0 else 0.0
    decoder = client.stats
    summary = {
        "received": stats.received,
        "corrupt": decoder.corrupt,
        "gaps": stats.gaps,
        "missing": stats.missing,
        "missing_exact": stats.resets == 0 and reconnects == 0 and sent is not None,
        "resets": stats.resets,
        "reconnects": reconnects,
        "duplicates": stats.duplicates,
        "garbage_bytes": decoder.garbage_bytes,
        "sent_last_stream": sent,
        "rate_sps": round(len(samples) / elapsed, 1) if elapsed > 0 else 0.0,
        "device_rate_sps": round(device_rate, 1),
        "device_errors": dict(errors),
    }
    if failure is not None:
        summary["incomplete"] = str(failure) or "interrupted"
    return summary, failure


def _dump(path: Path, samples: np.ndarray, streams: np.ndarray) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["seq", "a0", "a1", "a2", "contact", "ticks_ms", "stream"])
        for row, stream in zip(samples.tolist(), streams.tolist()):
            seq, ticks, a0, a1, a2, contact = row
            writer.writerow([seq, a0, a1, a2, contact, ticks, stream])
    tmp.replace(path)
