"""``station recover [DIR]``: finalize runs left open by a crash and mark them incomplete."""

from __future__ import annotations

import argparse
from pathlib import Path


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", nargs="?", help="folder (recursive; default: the configured runs folder)")


def run(args: argparse.Namespace) -> int:
    from station.acquire.config import StationConfig
    from station.storage.recovery import recover

    folder = Path(args.dir or StationConfig.load().runs_dir)
    results = recover(folder)
    if not results:
        print(f"nothing to recover under {folder}")
        return 0
    for r in results:
        print(f"{r.action:10} {r.path}: {r.detail}")
    return 1 if any(r.action == "failed" for r in results) else 0
