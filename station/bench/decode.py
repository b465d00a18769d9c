"""Benchmark: host decode + store throughput on a recorded byte stream.

``python -m station.bench decode [--samples N] [--short N] [--chunk BYTES]``

A byte stream of sample frames is recorded to a file first (the firmware's frame format,
with a garbage burst and a corrupt frame every 50,000 frames, as a USB line delivers after a
reset or a glitch). Then, in a fresh process per length, the stream is read back in
``--chunk``-byte reads (like a serial port), decoded (``FrameDecoder``), turned into rows
(``SampleProcessor``: sequence tracking, calibration, segmentation) and stored
(``RunWriter``, flushing to disk every 0.25 s). It prints samples/s and the process's peak
RSS for a short and a long run: memory must not grow with run length.
"""

from __future__ import annotations

import argparse
import binascii
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

GARBAGE = b"\r\nAuto-reload is off.\r\ncode.py output:\r\n"


def record_stream(path: Path, n_samples: int, *, rate_sps: int = 860, block: int = 50_000) -> int:
    """Write ``n_samples`` sample frames (plus garbage and corrupt frames) to ``path``.

    Returns the number of corrupt frames written (they carry no valid sample).
    """
    from station.acquire.protocol import _WIRE_SAMPLE  # the wire layout, defined once by B
    from station.firmware import protocol as wire

    corrupt = 0
    with open(path, "wb") as fh:
        for start in range(0, n_samples, block):
            n = min(block, n_samples - start)
            seq = np.arange(start, start + n, dtype=np.int64)
            frames = np.zeros(n, dtype=_WIRE_SAMPLE)
            frames["sync"] = wire.SYNC0 | (wire.SYNC1 << 8)
            frames["type"] = wire.T_SAMPLE
            frames["len"] = wire.SAMPLE_PAYLOAD_LEN
            frames["seq"] = seq % wire.SEQ_MODULUS
            frames["ticks_ms"] = (seq * 1000 // rate_sps) % wire.TICKS_MODULUS
            phase = 2 * np.pi * seq / (rate_sps * 2.0)  # a press and release every 2 s
            frames["a1"] = (13000 + 4000 * np.sin(phase)).astype("i2")
            frames["a2"] = 26666
            frames["a0"] = (13333 - 300 * np.clip(np.sin(phase), 0, None)).astype("i2")
            raw = frames.view(np.uint8).reshape(n, -1)
            crc = np.fromiter((binascii.crc_hqx(r[2:-2].tobytes(), 0xFFFF) for r in raw), dtype=np.uint16, count=n)
            frames["crc"] = crc
            fh.write(GARBAGE)
            fh.write(frames.tobytes())
            bad = frames[:1].copy()
            bad["a0"] ^= 0x55  # same frame, payload flipped: fails its CRC
            fh.write(bad.tobytes())
            corrupt += 1
    return corrupt


def run_once(stream: Path, runs_dir: Path, chunk: int) -> dict:
    """Decode + store one recorded stream; returns the figures (in this process)."""
    from station.acquire.calibration import Calibration
    from station.acquire.pipeline import SampleProcessor
    from station.acquire.protocol import FrameDecoder
    from station.storage.writer import RunWriter

    decoder = FrameDecoder()
    processor = SampleProcessor(Calibration())
    writer = RunWriter.create(runs_dir, sample="bench", batch="bench", min_free_bytes=0)
    t0 = time.perf_counter()
    with open(stream, "rb", buffering=0) as fh:
        while True:
            data = fh.read(chunk)
            if not data:
                break
            out = processor.process(decoder.feed(data))
            if len(out.rows):
                writer.append(out.rows)
            writer.flush_if_due()
    stats = decoder.stats
    writer.update_wire({"frames": stats.frames, "corrupt": stats.corrupt, "garbage_bytes": stats.garbage_bytes})
    writer.close("ok")
    elapsed = time.perf_counter() - t0
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # before the check below
    import h5py

    with h5py.File(writer.path, "r") as h5:
        seq = h5["entry/data/seq"][()]
    contiguous = bool(len(seq) and seq[0] == 0 and np.all(np.diff(seq) == 1))
    return {
        "samples": int(len(seq)), "seconds": elapsed, "samples_per_s": len(seq) / elapsed,
        "peak_rss_mb": peak_mb,
        "corrupt": stats.corrupt, "contiguous_seq": contiguous,
        "file_mb": os.path.getsize(writer.path) / 1e6,
    }


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m station.bench decode")
    parser.add_argument("--samples", type=int, default=2_000_000, help="long run length (samples)")
    parser.add_argument("--short", type=int, default=200_000, help="short run length, for the memory comparison")
    parser.add_argument("--chunk", type=int, default=4096, help="bytes per read, like a serial port (default 4096)")
    parser.add_argument("--child", nargs=2, metavar=("STREAM", "RUNS"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(run_once(Path(args.child[0]), Path(args.child[1]), args.chunk)))
        return 0
    with tempfile.TemporaryDirectory(prefix="station-bench-") as tmp:
        tmp_path = Path(tmp)
        results = []
        for n in (args.short, args.samples):
            stream = tmp_path / f"stream-{n}.bin"
            t = time.perf_counter()
            corrupt = record_stream(stream, n)
            print(f"recorded {n:,} samples ({stream.stat().st_size / 1e6:.1f} MB, {corrupt} corrupt frames) "
                  f"in {time.perf_counter() - t:.1f} s", flush=True)
            child = subprocess.run(
                [sys.executable, "-m", "station.bench", "decode", "--chunk", str(args.chunk),
                 "--child", str(stream), str(tmp_path / f"runs-{n}")],
                capture_output=True, text=True, check=False,
            )
            if child.returncode:
                print(child.stderr, file=sys.stderr)
                return 1
            r = json.loads(child.stdout)
            results.append(r)
            stream.unlink()
            print(f"decode+store {r['samples']:>9,} samples: {r['samples_per_s']:>10,.0f} samples/s "
                  f"({r['seconds']:.2f} s), peak RSS {r['peak_rss_mb']:.0f} MB, file {r['file_mb']:.1f} MB, "
                  f"corrupt rejected {r['corrupt']}, seq contiguous {r['contiguous_seq']}", flush=True)
        short, long_ = results
        ok = long_["samples_per_s"] >= 100_000 and long_["contiguous_seq"] and long_["samples"] == args.samples
        print(f"memory growth {short['samples']:,} -> {long_['samples']:,} samples: "
              f"{long_['peak_rss_mb'] - short['peak_rss_mb']:+.1f} MB; "
              f"target >= 100,000 samples/s: {'met' if ok else 'NOT met'}")
        return 0 if ok else 1
