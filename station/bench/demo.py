"""Benchmark: the headless demo end to end (``station demo --headless``), timed.

Virtual rig on a pty -> acquisition -> HDF5 runs -> comparison -> report, for the full demo
batch (7 profiles x 3 cuts x 2 cycles) or the subset given. Prints the wall time per stage.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m station.bench demo")
    parser.add_argument("--profiles", default=None, help="only these labels, e.g. A,B")
    parser.add_argument("--cuts", type=int, default=3)
    parser.add_argument("--cycles", type=int, default=2)
    args = parser.parse_args(argv)

    from station.workflow.demo import demo_plan
    from station.workflow.pipeline import run_headless_demo

    plan = demo_plan(cuts=args.cuts, cycles=args.cycles)
    if args.profiles:
        keep = {p.strip().upper() for p in args.profiles.split(",")}
        plan = plan.with_changes(profiles=tuple(p for p in plan.profiles if p.label in keep))
    marks: list[tuple[float, str]] = []
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="station-bench-demo-") as out:
        report = run_headless_demo(plan, Path(out), progress=lambda line: marks.append((time.monotonic(), line)))
        total = time.monotonic() - t0
        size_kb = report.stat().st_size / 1024
    cuts = len(plan.profiles) * plan.cuts
    recorded = [t for t, line in marks if line.startswith("[")]
    report_start = next((t for t, line in marks if "writing the report" in line), t0 + total)
    print(f"headless demo: {len(plan.profiles)} profiles x {plan.cuts} cuts x {plan.cycles} cycles")
    print(f"  total           {total:6.1f} s   (target: under 60 s)")
    if recorded:
        print(f"  acquisition     {report_start - t0:6.1f} s   ({(report_start - t0) / cuts:.2f} s per cut)")
    print(f"  report          {t0 + total - report_start:6.1f} s   ({size_kb:.0f} kB HTML)")
    return 0
