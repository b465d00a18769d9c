"""``station demo``: the app on the virtual rig with the seven-profile demo batch.

``--headless --out DIR`` runs the same batch end to end without the UI (virtual rig on a pty
-> acquisition -> HDF5 runs -> comparison -> report) and prints the report's path last.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from station.errors import UsageError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--headless", action="store_true", help="run the whole batch without the UI")
    parser.add_argument("--out", type=Path, help="output folder of the headless run (runs/ and report/)")
    parser.add_argument("--runs-dir", type=Path, default=None, help="where the app stores runs (default: runs/)")
    parser.add_argument("--seed", type=int, default=0, help="virtual rig seed (default 0)")
    parser.add_argument("--cuts", type=int, default=3, help="cuts per profile (default 3)")
    parser.add_argument("--cycles", type=int, default=None, help="cycles per cut (default 3 in the app, 2 headless)")
    parser.add_argument("--profiles", default=None, help="only these profile labels, e.g. A,C")


def _plan(args: argparse.Namespace, headless: bool):
    from station.workflow.demo import demo_plan

    cycles = args.cycles if args.cycles is not None else (2 if headless else 3)
    plan = demo_plan(cuts=args.cuts, cycles=cycles, name=_batch_name(headless))
    if args.profiles:
        wanted = [p.strip().upper() for p in args.profiles.split(",") if p.strip()]
        unknown = sorted(set(wanted) - {p.label for p in plan.profiles})
        if unknown:
            raise UsageError(f"station demo: no profile {', '.join(unknown)} in the demo batch (A-G)")
        plan = plan.with_changes(profiles=tuple(p for p in plan.profiles if p.label in wanted))
    return plan


def _batch_name(headless: bool) -> str:
    from datetime import datetime

    return "demo-" + datetime.now().strftime("%Y%m%d-%H%M%S") if not headless else "demo"


def run(args: argparse.Namespace) -> int:
    if args.headless:
        if args.out is None:
            raise UsageError("station demo --headless needs --out DIR (where runs and the report go)")
        from station.workflow.pipeline import run_headless_demo

        report = run_headless_demo(
            _plan(args, headless=True), args.out, seed=args.seed,
            progress=lambda line: print(line, file=sys.stderr, flush=True),
        )
        print(report)
        return 0
    if args.out is not None:
        raise UsageError("--out is for --headless; the app stores runs in --runs-dir")
    from station.ui.app import StationApp
    from station.workflow.bench import Bench
    from station.workflow.virtual import VirtualBench

    runs_dir = args.runs_dir or Path("runs")
    bench = Bench(runs_dir, virtual=VirtualBench(seed=args.seed), operator="demo")
    StationApp(bench, plan=_plan(args, headless=False), start="batch").run()
    return 0
