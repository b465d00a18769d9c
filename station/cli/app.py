"""``station app``: open the bench app on a rig found on USB (or the port given)."""

from __future__ import annotations

import argparse
from pathlib import Path


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--port", help="serial port or pyserial URL of the rig (default: find it on USB)")
    parser.add_argument("--plan", type=Path, help="a batch plan (TOML) to open on the Batch screen")
    parser.add_argument("--runs-dir", type=Path, default=None, help="where runs are stored (default: runs/)")
    parser.add_argument("--operator", default="", help="your name or initials, stored in every run")


def run(args: argparse.Namespace) -> int:
    from station.workflow.plan import load_plan

    plan = load_plan(args.plan) if args.plan else None
    from station.ui.app import StationApp
    from station.workflow.bench import Bench

    runs_dir = args.runs_dir or _default_runs_dir()
    bench = Bench(runs_dir, port=args.port, operator=args.operator)
    app = StationApp(bench, plan=plan, start="batch" if plan else "rig")
    app.run()
    return 0


def _default_runs_dir() -> Path:
    from station.acquire.config import StationConfig

    return Path(StationConfig.load().runs_dir).expanduser()
