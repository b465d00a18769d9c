"""``station report BATCH_DIR --out DIR [--pdf]``: the batch report a lab sends.

Writes ``report.html`` (self-contained: inline CSS and SVG figures), the CSV tables beside it,
``spring_table.json`` when the batch holds spring samples, and ``report.pdf`` with ``--pdf``.
Prints the report's path last.
"""

from __future__ import annotations

import argparse

from station.textsafe import printable


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("batch_dir", metavar="BATCH_DIR", help="folder of the batch's run files (e.g. runs/demo)")
    parser.add_argument("--out", required=True, metavar="DIR", help="folder to write the report into")
    parser.add_argument("--pdf", action="store_true", help="also write report.pdf")
    parser.add_argument("--limits", metavar="FILE",
                        help="pass/fail limits per profile (JSON; see docs/reports.md)")
    parser.add_argument("--mode", choices=("sandbox", "exact"), default="sandbox",
                        help="estimator mode for the comparison (default sandbox)")
    parser.add_argument("--spring-table", metavar="FILE",
                        help="lab-calibrated spring table for the estimates (default: the paper's)")
    parser.add_argument("--weber", type=float, default=0.10, metavar="W",
                        help="Weber fraction of the force JND (default 0.10)")
    parser.add_argument("--jnd-floor", type=float, default=0.05, metavar="N",
                        help="smallest perceptible force difference, N (default 0.05)")


def run(args: argparse.Namespace) -> int:
    from station.model.batch import load_limits
    from station.model.compare import JND
    from station.reports.build import build_report

    jnd = JND(weber=args.weber, floor_n=args.jnd_floor)
    limits = load_limits(args.limits) if args.limits else None
    table = None
    if args.spring_table:
        from station.model.springs import load_table

        table = load_table(args.spring_table)
    res = build_report(args.batch_dir, args.out, pdf=args.pdf, limits=limits, jnd=jnd,
                       mode=args.mode, table=table)
    s = res.data.summary
    print(f"batch {res.data.name}: {len(s.profiles)} profile(s), {s.n_cuts} cut(s), "
          f"{sum(len(f.fits) for f in res.data.springs)} spring sample(s), {len(s.flags)} flag(s)")
    for f in s.flags:
        print(printable(f"  flag: {f}"))
    for sk in res.data.skipped:
        print(printable(f"  not included: {sk}"))
    print(printable(f"CSV tables: {', '.join(p.name for p in res.csvs)}"))
    if res.spring_table:
        print(printable(f"lab spring table: {res.spring_table}"))
    if res.pdf:
        print(printable(f"PDF: {res.pdf}"))
    print(printable(res.html))
    return 0
