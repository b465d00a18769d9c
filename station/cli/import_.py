"""``station import FILE``: FD data from another rig (CSV, force-gauge export) as a run.

The formats read are listed in ``docs/import.md``; a file the reader cannot place gets a
one-line error saying what is missing and which option maps it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from station.errors import UsageError

FORCE_UNITS = ("N", "mN", "kN", "gf", "kgf", "lbf", "ozf")
DISP_UNITS = ("mm", "um", "cm", "m", "in")
TIME_UNITS = ("s", "ms", "min")


def _unit(kind: str, shown: tuple[str, ...]):
    """An argparse type accepting any unit the importer knows for ``kind``, in any case
    (``LBF``, ``lbF``, ``inch``, ``µm``)."""

    def parse(text: str) -> str:
        from station.storage.import_text import known_unit

        if known_unit(text) != kind:
            raise argparse.ArgumentTypeError(f"unknown unit {text!r}; choose from {', '.join(shown)}")
        return text.strip()

    return parse


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="CSV/TXT export: Imada, Mark-10, Instron Bluehill, Vernier, texture "
                                     "analyser, key-switch testers or any table with force and displacement")
    parser.add_argument("--sample", help="sample ID (default: the file name)")
    parser.add_argument("--batch", default="imported", help="batch (folder under the runs folder; default imported)")
    parser.add_argument("--cut", type=int, default=1, help="cut number (default 1)")
    parser.add_argument("--operator", default=None, help="operator (default: from the station config)")
    parser.add_argument("--runs-dir", help="runs folder (default: from the station config)")
    col = "as named in the file (with or without its unit) or its number, 1 = first"
    parser.add_argument("--force-col", metavar="COL", help=f"force column, {col}")
    parser.add_argument("--force-unit", type=_unit("force", FORCE_UNITS), metavar="UNIT",
                        help=f"force unit, when the file does not say or says it wrong ({', '.join(FORCE_UNITS)})")
    parser.add_argument("--disp-col", metavar="COL", help=f"displacement column, {col}")
    parser.add_argument("--disp-unit", type=_unit("disp", DISP_UNITS), metavar="UNIT",
                        help=f"displacement unit, when the file does not say or says it wrong ({', '.join(DISP_UNITS)})")
    parser.add_argument("--contact-col", metavar="COL",
                        help=f"contact (switch) column: 0/1, ON/OFF or true/false; {col} (found by name if omitted)")
    parser.add_argument("--time-col", metavar="COL", help=f"time column, {col} (found by name if omitted)")
    parser.add_argument("--time-unit", type=_unit("time", TIME_UNITS), metavar="UNIT",
                        help=f"time unit, when the file does not say or says it wrong ({', '.join(TIME_UNITS)}; default s)")
    parser.add_argument("--no-contact", action="store_true",
                        help="do not look for a contact column by name (a column the reader took for one is not)")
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
        time_unit=args.time_unit,
        auto_sign=not args.keep_sign, rate_sps=args.rate, find_contact=not args.no_contact,
    )
    path = import_file(
        src, args.runs_dir or config.runs_dir, sample=args.sample, batch=args.batch, cut=args.cut,
        operator=args.operator if args.operator is not None else config.operator, opts=opts,
        rig=rig, spring=spring,
    )
    print(path)
    return 0
