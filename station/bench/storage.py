"""Run file size and write cadence of a long live recording, through the real RunWriter.

A 5-minute run at the rig's full rate is synthesized from the virtual rig's physics (see
:mod:`station.bench._synth`) and handed to :class:`~station.storage.writer.RunWriter` the way
:class:`~station.acquire.acquisition.Acquisition` hands it: one small block per serial read
(measured on the virtual rig at 860 SPS configured: ~296 samples/s delivered, a median of 1
and a mean of 1.06 samples per ``append``, one read every ~3 ms). The writer's clock is the
rig's clock, so flushes and fsyncs happen at their real rig-time cadence, but the run is
written as fast as the machine allows (not in real time).

Prints bytes on disk per sample, the ratio to the samples' data (the rows as stored, 44 B,
and the wire frames, 22 B), and the measured flush and fsync intervals.

    python -m station.bench storage [--seconds 300] [--rate 296]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from station.firmware import protocol as wire
from station.storage import layout

#: Samples per second the virtual rig delivers at the full configured rate (860 SPS ADC,
#: three channels per sample): measured with `station acquire` on `station sim`.
FULL_RATE_SPS = 296.0


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m station.bench storage")
    parser.add_argument("--seconds", type=float, default=300.0, help="run length (default 300)")
    parser.add_argument("--rate", type=float, default=FULL_RATE_SPS, help="samples per second")
    parser.add_argument("--dir", default="", help="folder for the run (default: a temporary one)")
    args = parser.parse_args(argv)
    if args.dir:
        Path(args.dir).mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=args.dir or None) as tmp:
        figures = run_once(Path(tmp), seconds=args.seconds, rate_sps=args.rate)
    for key, value in figures.items():
        print(f"{key:28} {value:.6g}" if isinstance(value, float) else f"{key:28} {value}")
    return 0


def run_once(runs_dir: Path, *, seconds: float, rate_sps: float) -> dict:
    from station.bench._synth import synth_rows
    from station.storage.writer import RunWriter

    rows = synth_rows(seconds=seconds, rate_sps=rate_sps)
    clock_s = [0.0]
    fsyncs: list[float] = []
    flushes: list[float] = []
    real_fsync = os.fsync

    def counting_fsync(fd: int) -> None:
        fsyncs.append(clock_s[0])
        real_fsync(fd)

    writer = RunWriter.create(runs_dir, sample="bench", batch="bench", min_free_bytes=0,
                              clock=lambda: clock_s[0])
    real_flush = writer._h5.flush  # noqa: SLF001 - the benchmark counts hand-offs to the OS

    def counting_flush() -> None:
        flushes.append(clock_s[0])
        real_flush()

    writer._h5.flush = counting_flush  # type: ignore[method-assign]
    os.fsync = counting_fsync  # type: ignore[assignment]
    t0 = time.perf_counter()
    try:
        # Blocks as the acquisition hands them: mostly one sample, sometimes two.
        rng = np.random.default_rng(0)
        sizes = np.where(rng.random(len(rows)) < 0.06, 2, 1)
        start = 0
        for size in sizes:
            if start >= len(rows):
                break
            block = rows[start:start + size]
            start += len(block)
            clock_s[0] = float(block["time_s"][-1])
            writer.append(block)
        writer.close("ok")
    finally:
        os.fsync = real_fsync  # type: ignore[assignment]
    elapsed = time.perf_counter() - t0
    size = writer.path.stat().st_size
    n = len(rows)
    row_bytes = n * layout.ROW_DTYPE.itemsize
    wire_bytes = n * wire.SAMPLE_FRAME_LEN
    live = [t for t in flushes if t < clock_s[0]]
    return {
        "samples": n,
        "run_seconds": seconds,
        "rate_sps": rate_sps,
        "file_bytes": size,
        "bytes_per_sample": size / n,
        "row_data_bytes": row_bytes,
        "file_per_row_data": size / row_bytes,
        "wire_data_bytes": wire_bytes,
        "file_per_wire_data": size / wire_bytes,
        "max_flush_interval_ms": _max_gap_ms(live),
        "max_fsync_interval_ms": _max_gap_ms([t for t in fsyncs if t < clock_s[0]]),
        "flushes": len(flushes),
        "fsyncs": len(fsyncs),
        "write_seconds": elapsed,
        "cpu_us_per_sample": elapsed / n * 1e6,
    }


def _max_gap_ms(times: list[float]) -> float:
    if len(times) < 2:
        return float("nan")
    return float(np.max(np.diff(times)) * 1e3)
