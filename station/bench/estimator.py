"""Benchmark: median time per estimated FD curve (100-vertex profile, 51 and 1001 samples).

``python -m station.bench estimator [--repeat N] [--mode sandbox|exact|both]`` prints the
median and the spread. Targets on the 2-core lab machine: <= 1 ms at 51 samples and
<= 10 ms at 1001 samples per side (the published sandbox: about 640 ms per 51-sample curve in
Node). ``--cli`` measures through the command line instead: per curve = (time for
``station estimate`` over 201 profiles - time for 1) / 200, 100-vertex wave profiles of
slightly different amplitudes, sandbox mode, fabrication checks included.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def hundred_vertex_profile(amplitude_mm: float = 0.5):
    """A 100-vertex wave (3 periods) sampled every ~0.093 mm."""
    from station.model.generators import wave

    prof = wave(amplitude_mm=amplitude_mm, step_mm=9.0 / 96.5)
    assert len(prof.points) == 100, len(prof.points)
    return prof


def _time(fn, repeat: int) -> list[float]:
    fn()  # warm-up (imports, caches)
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def _child_cpu_s() -> float:
    import resource

    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def _cli(repeat: int) -> int:
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    from station.model.profile import save_profile

    with tempfile.TemporaryDirectory(prefix="station-bench-") as tmp:
        files = []
        for i in range(201):
            prof = hundred_vertex_profile(0.4 + 0.001 * i)
            files.append(str(save_profile(prof, Path(tmp) / f"wave_{i:03d}.json")))
        print(f"station estimate through the CLI: 100-vertex wave profiles, sandbox mode, json output, {repeat} repeats")
        for step, n in ((0.2, 51), (0.01, 1001)):
            wall: dict[int, float] = {}
            cpu: dict[int, float] = {}
            for count in (1, 201):
                cmd = [sys.executable, "-m", "station", "estimate", "--mode", "sandbox", "--step", str(step),
                       "--format", "json", *files[:count]]
                times, cpus = [], []
                for _ in range(repeat):
                    t0, c0 = time.perf_counter(), _child_cpu_s()
                    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                    times.append(time.perf_counter() - t0)
                    cpus.append(_child_cpu_s() - c0)
                wall[count], cpu[count] = statistics.median(times), statistics.median(cpus)
            per = (wall[201] - wall[1]) / 200 * 1e3
            per_cpu = (cpu[201] - cpu[1]) / 200 * 1e3
            print(f"  {n:>5} samples: 1 profile {wall[1]:.2f} s, 201 profiles {wall[201]:.2f} s -> {per:.2f} ms per curve"
                  f" (CPU time: {per_cpu:.2f} ms per curve)")
    return 0


def main(argv: list[str]) -> int:
    from station.model.estimator import estimate
    from station.model.mechanism import Mechanism

    parser = argparse.ArgumentParser(prog="python -m station.bench estimator")
    parser.add_argument("--repeat", type=int, default=21)
    parser.add_argument("--mode", choices=("sandbox", "exact", "both"), default="both")
    parser.add_argument("--cli", action="store_true", help="time `station estimate` over 201 profiles vs 1")
    args = parser.parse_args(argv)
    if args.cli:
        return _cli(max(1, args.repeat // 7))  # 3 by default: 201 curves per run already

    prof = hundred_vertex_profile()
    modes = ("sandbox", "exact") if args.mode == "both" else (args.mode,)
    print(f"estimator benchmark: {len(prof.points)}-vertex profile {prof.name!r}, single-sided, base spring on")
    for double in (False, True):
        mech = Mechanism(prof, right=hundred_vertex_profile(0.7) if double else None)
        label = "double, asymmetric (two sides)" if double else "single"
        for mode in modes:
            for step, n in ((0.2, 51), (0.01, 1001)):
                rep = args.repeat if n == 51 else max(5, args.repeat // 3)
                times = _time(lambda: estimate(mech, mode=mode, step_mm=step, fabrication_checks=False), rep)
                med = statistics.median(times) * 1e3
                target = 1.0 if n == 51 else 10.0
                flag = "ok" if med <= target * (2 if double else 1) else "SLOW"
                print(
                    f"  {label:<30} {mode:<7} {n:>5} samples: median {med:7.2f} ms "
                    f"(min {min(times) * 1e3:.2f}, max {max(times) * 1e3:.2f}, n={rep}; target {target:g} ms per side) {flag}"
                )
    # For information (no target): a profile of sharp corners, which both modes fillet; the
    # exact mode replaces each fillet by about 30 chords.
    from station.model.generators import sawtooth

    saw = Mechanism(sawtooth())
    for mode in modes:
        for step, n in ((0.2, 51), (0.01, 1001)):
            rep = args.repeat if n == 51 else max(5, args.repeat // 3)
            times = _time(lambda: estimate(saw, mode=mode, step_mm=step, fabrication_checks=False), rep)
            print(f"  {'sawtooth, 8 fillets (info)':<30} {mode:<7} {n:>5} samples: median {statistics.median(times) * 1e3:7.2f} ms")
    # Sanity: the figures are for real curves.
    est = estimate(Mechanism(prof), step_mm=0.2, fabrication_checks=False)
    print(f"  peak {np.max(est.forward_n):.3f} N, {sum(s == 'contact' for s in est.status)}/51 samples in contact")
    return 0
