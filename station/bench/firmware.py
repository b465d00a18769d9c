"""Benchmark: does the installed firmware fit the Trinket M0's heap?

``python -m station.bench firmware [--samples N] [--budget BYTES] [--resolution BYTES]``

Runs the files ``station firmware install`` writes on ``micropython-m0`` (a 32-bit
MicroPython with a fixed heap; ``../shared/tools`` or ``$STATION_MICROPYTHON``), driven by the
station's RigClient over a pty: identify, configure, start, ``--samples`` sample frames,
status, stop. A heap passes when all of it answers, with 0 corrupt frames, no seq gap, and
the stop reply counting every frame. Heap sizes are the firmware's budget plus what the
interpreter's stand-ins for the board's modules keep (measured first, as tools/README.md
says). Prints:

- the stand-ins' heap, and the run at ``--budget`` (16,384 B: about 8 % under the 17,808 B
  a Trinket M0 leaves code.py), with the bytes allocated per frame and the heap low-water
  (``STATION_ALLOC_PROBE=1``: between the 500th and 1,500th write, garbage collection held
  off; the low-water is the least ``gc.mem_free()`` seen at a write, garbage included);
- the smallest budget that passes, by bisection (fragmentation makes pass/fail not quite
  monotonic in the heap size, so the figure is that of the bisection, rounded up to
  ``--resolution``);
- the source and on-drive (512 B clusters) sizes of the installed files.
"""

from __future__ import annotations

import argparse

BOARD_HEAP_BYTES = 17_808  # gc.mem_free() at the REPL, CircuitPython 7.2.2 on a SAMD21


def _line(run) -> str:
    if not run.ok:
        return f"FAILS ({run.error or 'corrupt/gaps'}; console: {run.console.strip().splitlines()[-1:]})"
    probe = run.probe
    per_frame = f"{probe.bytes_per_write:.1f} B/frame, low-water {probe.low_free_bytes:,} B free" if probe else ""
    return (f"ok: {run.samples:,} frames, {run.corrupt} corrupt, {run.gaps} gaps, stop counted "
            f"{run.sent:,}; {per_frame}; status mem_free {run.status['mem_free']:,} B")


def smallest_budget(standins: int, n_samples: int, lo: int, hi: int, resolution: int) -> int:
    """The smallest budget in (lo, hi] that passes, by bisection (hi must pass)."""
    from station.sim.micropython_m0 import stream_session

    while hi - lo > resolution:
        mid = (lo + hi) // 2
        if stream_session(standins + mid, n_samples).ok:
            hi = mid
        else:
            lo = mid
    return hi


def main(argv: list[str]) -> int:
    from station.firmware_install import plan_install
    from station.sim.micropython_m0 import require_interpreter, standin_bytes, stream_session

    parser = argparse.ArgumentParser(prog="python -m station.bench firmware")
    parser.add_argument("--samples", type=int, default=3000, help="sample frames per run")
    parser.add_argument("--budget", type=int, default=16_384, help="the firmware's heap budget, B")
    parser.add_argument("--resolution", type=int, default=64, help="bisection step, B")
    args = parser.parse_args(argv)

    interpreter = require_interpreter()
    standins = standin_bytes(interpreter)
    print(f"micropython-m0: {interpreter}")
    print(f"stand-in modules keep {standins:,} B; heap = budget + {standins:,} B")
    at_budget = stream_session(standins + args.budget, args.samples, alloc_probe=True)
    print(f"budget {args.budget:,} B (heap {standins + args.budget:,} B): {_line(at_budget)}")
    if at_budget.ok:
        needed = smallest_budget(standins, args.samples, 4096, args.budget, args.resolution)
        print(f"heap needed (bisection, {args.resolution} B steps): {needed:,} B beyond the stand-ins "
              f"({BOARD_HEAP_BYTES - needed:,} B under the board's {BOARD_HEAP_BYTES:,} B)")
    plan = plan_install()
    print("installed files (source B, on drive B):")
    for item in plan.files:
        print(f"  {item.dest:<14} {item.size_bytes:>7,} {item.on_drive_bytes:>7,}")
    print(f"  {'total':<14} {plan.total_bytes:>7,} {plan.on_drive_bytes:>7,}")
    print("before (issue 9, adafruit_ads1x15 firmware): ~51,200 B heap needed, ~8-12 B/frame, "
          "~50 KB on the drive")
    return 0 if at_budget.ok else 1
