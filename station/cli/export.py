"""``station export RUN --csv [--out FILE]``: a run as CSV with a units row."""

from __future__ import annotations

import argparse
import sys

from station.errors import UsageError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", help="run file (.h5)")
    parser.add_argument("--csv", action="store_true", required=True, help="export as CSV (the one format)")
    parser.add_argument("--out", metavar="FILE", help="output file (default: beside the run, .csv); '-' for stdout")


def run(args: argparse.Namespace) -> int:
    from station.storage.export import export_csv, write_csv

    if args.out == "-":
        write_csv(args.run, sys.stdout)
        return 0
    if args.out and args.out.endswith(".h5"):
        raise UsageError("--out must not be an .h5 file")
    print(export_csv(args.run, args.out))
    return 0
