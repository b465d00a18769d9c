"""``station import FILE``: FD data from another rig (CSV, force-gauge export) as a run."""

from __future__ import annotations

import argparse
from pathlib import Path

from station.errors import UsageError


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="CSV file: generic, or a force-gauge export (e.g. Imada Force Recorder)")
    parser.add_argument("--sample", help="sample ID (default: the file name)")
    parser.add_argument("--batch", default="imported", help="batch (folder under the runs folder; default imported)")
    parser.add_argument("--cut", type=int, default=1, help="cut number (default 1)")
    parser.add_argument("--operator", default=None, help="operator (default: from the station config)")
    parser.add_argument("--runs-dir", help="runs folder (default: from the station config)")
    parser.add_argument("--force-col", help="name of the force column")
    parser.add_argument("--force-unit", choices=["N", "mN", "gf", "kgf", "lbf"], help="force unit when the file does not say")
    parser.add_argument("--disp-col", help="name of the displacement column")
    parser.add_argument("--disp-unit", choices=["mm", "um", "in"], help="displacement unit when the file does not say")
    parser.add_argument("--contact-col", help="name of a contact (switch) column, 0/1")
    parser.add_argument("--time-col", help="name of the time column (s; found by name if omitted)")
    parser.add_argument("--rate", type=float, default=100.0, metavar="SPS",
                        help="rows per second when the file has no time column (default 100)")
    parser.add_argument("--rig", choices=["mechanism", "side-spring", "base-spring"], default=None,
                        help="what was measured (default: side-/base-spring with --spring, else mechanism)")
    parser.add_argument("--spring", metavar="SPEC", help="spring under test: side:1.2 or base:20x1.4")
    parser.add_argument("--keep-sign", action="store_true",
                        help="keep signs as in the file (default: make pressing positive)")


def run(args: argparse.Namespace) -> int:
    from station.acquire.config import StationConfig
    from station.storage.importers import ImportOptions, import_file

    src = Path(args.file)
    if not src.is_file():
        raise UsageError(f"no such file: {src}")
    if args.cut < 1:
        raise UsageError("--cut must be 1 or more")
    if not args.rate > 0:
        raise UsageError("--rate must be positive")
    from station.cli.acquire import parse_spring

    spring = parse_spring(args.spring) if args.spring else None
    rig = args.rig or (f"{spring['kind']}-spring" if spring else "mechanism")
    if spring and rig != f"{spring['kind']}-spring":
        raise UsageError(f"--rig {rig} does not match --spring {args.spring}")
    config = StationConfig.load()
    opts = ImportOptions(
        force_col=args.force_col, force_unit=args.force_unit, disp_col=args.disp_col,
        disp_unit=args.disp_unit, contact_col=args.contact_col, time_col=args.time_col,
        auto_sign=not args.keep_sign, rate_sps=args.rate,
    )
    path = import_file(
        src, args.runs_dir or config.runs_dir, sample=args.sample, batch=args.batch, cut=args.cut,
        operator=args.operator if args.operator is not None else config.operator, opts=opts,
        rig=rig, spring=spring,
    )
    print(path)
    return 0
