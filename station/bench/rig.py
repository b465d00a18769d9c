"""Benchmark: frame rates of the virtual rig, and the host decoder alone.

``python -m station.bench rig [--seconds S] [--samples N]``

1. The virtual rig (the real firmware on the host modules, emulated ADS1115, real pty, real
   client) streams for ``--seconds`` at each data rate, with the pot supply read every 16th
   frame (the default) and every frame; it prints the frames per second the host received
   and the device's own count.
2. The decoder alone: ``--samples`` sample frames fed in 4 KB reads (like a serial port) and
   in one piece; it prints samples per second.
"""

from __future__ import annotations

import argparse
import time


def rig_rates(seconds: float) -> list[tuple[int, int, float, float]]:
    from station.acquire.client import RigClient
    from station.acquire.transport import open_transport
    from station.sim.rig import VirtualRig

    rows = []
    rig = VirtualRig()
    rig.start()
    try:
        with RigClient(open_transport(rig.path)) as client:
            client.identify()
            for rate in (860, 475, 250, 128):
                for supply_every in (16, 1):
                    client.configure(rate_sps=rate, supply_every=supply_every)
                    client.start()
                    received = 0
                    t0 = time.monotonic()
                    while time.monotonic() - t0 < seconds:
                        received += len(client.read(0.2).samples)
                    elapsed = time.monotonic() - t0
                    status = client.status()
                    client.stop()
                    received += len(client.read(0.05).samples)
                    rows.append((rate, supply_every, received / elapsed, status.rate_sps))
    finally:
        rig.stop()
    return rows


def decoder_rate(n: int) -> tuple[float, float]:
    from station.acquire.protocol import FrameDecoder
    from station.firmware import protocol as wire

    buf = wire.new_sample_buffer()
    frames = []
    for i in range(n):
        wire.pack_sample(buf, i % wire.SEQ_MODULUS, i, i & 0x7FFF, -(i & 0x7FFF), 26000, i & 1)
        frames.append(bytes(buf))
    data = b"".join(frames)
    decoder = FrameDecoder()
    got = 0
    t0 = time.perf_counter()
    for i in range(0, len(data), 4096):
        got += len(decoder.feed(data[i : i + 4096]).samples)
    chunked = got / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    got = len(FrameDecoder().feed(data).samples)
    whole = got / (time.perf_counter() - t0)
    return chunked, whole


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m station.bench rig")
    parser.add_argument("--seconds", type=float, default=2.0, help="streaming time per setting")
    parser.add_argument("--samples", type=int, default=200_000, help="frames for the decoder test")
    args = parser.parse_args(argv)
    print("virtual rig (real firmware, emulated ADS1115, pty, RigClient), time scale 1:")
    print(f"  {'rate SPS':>8} {'A2 every':>8} {'host frames/s':>14} {'device frames/s':>16}")
    for rate, every, host, device in rig_rates(args.seconds):
        print(f"  {rate:>8} {every:>8} {host:>14.1f} {device:>16.1f}")
    chunked, whole = decoder_rate(args.samples)
    print(f"decoder: {chunked:,.0f} samples/s in 4 KB reads, {whole:,.0f} samples/s in one piece "
          f"({args.samples:,} frames)")
    return 0
