"""``station springs``: the side (Table 1) and base (Table 2) spring coefficient tables.

Prints the FEA slopes and the adjusted slopes (FEA x correction factor, or a lab table's
measured values). ``--json`` prints the versioned table document instead (the format that
``--spring-table`` files use).
"""

from __future__ import annotations

import argparse
import json

from station.model import springs


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--spring-table", metavar="FILE", help="show a lab-calibrated table instead of the paper's")
    parser.add_argument("--side-factor", type=float, default=None, metavar="F", help=f"side correction factor (default {springs.SIDE_FACTOR})")
    parser.add_argument("--base-factor", type=float, default=None, metavar="F", help=f"base correction factor (default {springs.BASE_FACTOR})")
    parser.add_argument("--json", action="store_true", help="print the table as JSON (station-spring-table v1)")


def run(args: argparse.Namespace) -> int:
    table = springs.load_table(args.spring_table) if args.spring_table else springs.PAPER_TABLE
    for name in ("side_factor", "base_factor"):
        value = getattr(args, name)
        if value is not None and not value > 0:
            from station.errors import UsageError

            raise UsageError(f"--{name.replace('_', '-')} must be positive")
    if args.side_factor is not None or args.base_factor is not None:
        table = table.with_factors(args.side_factor, args.base_factor)
    if args.json:
        print(json.dumps(table.to_dict(), indent=2))
        return 0
    src = f"{table.source}" + (f", {table.date}" if table.date else "")
    print(f"Table 1: side springs ({src})")
    print(f"  {'family':<7}{'T (mm)':>7}{'FEA (N/mm)':>12}{'factor':>8}{'adjusted (N/mm)':>17}")
    for r in springs.side_rows(table):
        print(f"  {r['family'] or '-':<7}{r['thickness_mm']:>7.1f}{r['fea_n_per_mm']:>12.4f}{r['factor']:>8.3f}{r['adjusted_n_per_mm']:>17.4f}")
    print()
    print(f"Table 2: base springs ({src})")
    print(f"  {'W (mm)':>7}{'T (mm)':>7}{'B (mm)':>8}{'FEA (N/mm)':>12}{'factor':>8}{'adjusted (N/mm)':>17}")
    for r in springs.base_rows(table):
        arm = f"{r['arm_mm']:.2f}" if r["arm_mm"] is not None else "-"
        print(f"  {r['width_mm']:>7.1f}{r['thickness_mm']:>7.1f}{arm:>8}{r['fea_n_per_mm']:>12.4f}{r['factor']:>8.3f}{r['adjusted_n_per_mm']:>17.4f}")
    print()
    print("Side slopes interpolate linearly in T within a family (A 1.0-1.5, B 1.6-2.0, C 2.1-2.5 mm);")
    print("base slopes bilinearly in W x T. Values outside the tables, or between families, are refused.")
    return 0
