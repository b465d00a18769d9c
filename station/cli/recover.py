"""``station recover [DIR]``: finalize runs left open by a crash and mark them incomplete."""

from __future__ import annotations

import argparse
from pathlib import Path

from station.textsafe import printable


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", nargs="?", help="folder (recursive; default: the configured runs folder)")


def run(args: argparse.Namespace) -> int:
    from station.acquire.config import StationConfig
    from station.storage.recovery import recover

    folder = Path(args.dir or StationConfig.load().runs_dir)
    if folder.is_file():
        return _recover_one(folder)
    results = recover(folder)
    if not results:
        print(printable(f"nothing to recover under {folder}"))
        return 0
    for r in results:
        print(printable(f"{r.action:10} {r.path}: {r.detail}"))
    return 1 if any(r.action == "failed" for r in results) else 0


def _recover_one(path: Path) -> int:
    """A single file named on the command line: anything but a run is an error."""
    from station.storage.reader import is_open_for_write, open_run_file
    from station.storage.recovery import recover_file

    if not is_open_for_write(path):
        with open_run_file(path):  # RunFormatError / StorageError when not a readable run
            pass
        print(printable(f"nothing to recover: {path} was closed properly"))
        return 0
    result = recover_file(path)
    print(printable(f"{result.action:10} {result.path}: {result.detail}"))
    return 1 if result.action == "failed" else 0
