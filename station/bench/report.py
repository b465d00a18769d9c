"""Benchmark: the batch report for 7 profiles x 3 cuts x 3 cycles at 250 SPS (target <= 10 s).

The 21 run files are synthesized from the virtual rig's physics (``station.bench._synth``:
the rig's bench source sampled at the ADC rate, real calibration, tare, segmentation and
RunWriter), because recording them through the pty at hand speed would take minutes. Then
``build_report`` (read, estimate, compare, batch statistics, figures, HTML and CSVs) is timed,
and once more with the PDF.

    python -m station.bench report [--cuts 3] [--cycles 3] [--rate 250] [--keep DIR]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

TARGET_S = 10.0


def make_batch(root: Path, *, cuts: int, cycles: int, rate_sps: float, seed: int = 1) -> tuple[Path, int]:
    """Write the demo batch's runs under ``root/bench``; returns the folder and sample count."""
    from station.bench._synth import synth_run
    from station.storage import load_run
    from station.workflow.demo import demo_plan

    n = 0
    for spec in demo_plan(cuts=cuts, cycles=cycles):
        mech = spec.build()
        for cut in range(1, cuts + 1):
            path, _ = synth_run(root, sample=spec.label, cut=cut, batch="bench", mechanism=mech,
                                seed=seed, cycles=cycles, rate_sps=rate_sps)
            n += len(load_run(path).data)
    return root / "bench", n


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m station.bench report", description=__doc__.splitlines()[0])
    ap.add_argument("--cuts", type=int, default=3)
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--rate", type=float, default=250.0, help="samples per second (default 250)")
    ap.add_argument("--repeat", type=int, default=2, help="timed report builds (default 2; the median is reported)")
    ap.add_argument("--keep", metavar="DIR", help="keep the runs and reports in DIR")
    args = ap.parse_args(argv)

    from station.reports.build import build_report

    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="station-bench-report-"))
    try:
        t0 = time.perf_counter()
        batch, n_samples = make_batch(root / "runs", cuts=args.cuts, cycles=args.cycles, rate_sps=args.rate)
        t_synth = time.perf_counter() - t0
        n_runs = len(list(batch.glob("*.h5")))
        print(f"batch: {n_runs} runs (7 profiles x {args.cuts} cuts x {args.cycles} cycles at "
              f"{args.rate:g} SPS), {n_samples} samples, synthesized in {t_synth:.2f} s")

        times = []
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            res = build_report(batch, root / "report")
            times.append(time.perf_counter() - t0)
        t_html = sorted(times)[len(times) // 2]
        t0 = time.perf_counter()
        res_pdf = build_report(batch, root / "report-pdf", pdf=True)
        t_pdf = time.perf_counter() - t0
        size_kb = res.html.stat().st_size / 1024
        print(f"report (HTML + {len(res.csvs)} CSVs): {t_html:.2f} s median of {len(times)} "
              f"(runs: {', '.join(f'{t:.2f}' for t in times)} s); {size_kb:.0f} KiB HTML")
        print(f"report with PDF: {t_pdf:.2f} s; {res_pdf.pdf.stat().st_size / 1024:.0f} KiB PDF")
        ok = t_html <= TARGET_S
        print(f"target <= {TARGET_S:g} s: {'met' if ok else 'MISSED'}")
        if args.keep:
            print(res.html)
        return 0 if ok else 1
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
