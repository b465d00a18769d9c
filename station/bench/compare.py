"""Benchmark: one comparison of a run with the built-in estimate (target <= 200 ms).

A 3-cycle run at 250 SPS of a demo profile (synthesized from the virtual rig's physics) is
compared with the sandbox estimate of its mechanism. Three figures, medians over repeats:
the comparison alone (estimate given), estimate + comparison, and load + estimate + comparison
(what ``station compare RUN`` does after start-up).

    python -m station.bench compare [--repeat 20] [--profile A..G]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

TARGET_MS = 200.0


def _median_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(times)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m station.bench compare", description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--profile", default="G", help="demo profile label (default G: bumps + detents)")
    args = ap.parse_args(argv)

    from station.bench._synth import synth_run
    from station.reports.collect import compare_run, estimate_of
    from station.storage import load_run
    from station.workflow.demo import demo_plan

    root = Path(tempfile.mkdtemp(prefix="station-bench-compare-"))
    try:
        spec = demo_plan().profile(args.profile)
        mech = spec.build()
        path, _ = synth_run(root, sample=spec.label, cut=1, batch="bench", mechanism=mech, seed=1, cycles=3)
        run = load_run(path)
        est = estimate_of(mech)
        cmp_ = compare_run(run, estimate=est)
        n = max(1, args.repeat)
        t_cmp = _median_ms(lambda: compare_run(run, estimate=est), n)
        t_est = _median_ms(lambda: compare_run(run), max(1, n // 4))
        t_all = _median_ms(lambda: compare_run(load_run(path)), max(1, n // 4))
        print(f"run: profile {spec.label} ({mech.sides}), {len(run.data)} samples, "
              f"{cmp_.grid_mm.size}-point estimate grid; RMSE {cmp_.press_metrics.rmse_n:.3f} N")
        print(f"comparison (estimate given): {t_cmp:.1f} ms median of {n}")
        print(f"estimate + comparison:       {t_est:.1f} ms median of {max(1, n // 4)}")
        print(f"load + estimate + comparison: {t_all:.1f} ms median of {max(1, n // 4)}")
        ok = t_est <= TARGET_MS
        print(f"target <= {TARGET_MS:g} ms (estimate + comparison): {'met' if ok else 'MISSED'}")
        return 0 if ok else 1
    finally:
        shutil.rmtree(root, ignore_errors=True)
