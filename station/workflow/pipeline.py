"""The headless demo: the demo batch end to end without the UI.

Virtual rig on a pty -> rig client -> acquisition thread -> HDF5 runs -> comparison -> report,
through exactly the objects the app uses (:class:`~station.workflow.bench.Bench` and
:class:`~station.workflow.runner.BatchRunner`); only the technician's key presses are replaced
by "accept every cut".
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Callable

from station.errors import CalibrationError, StationError
from station.workflow.plan import BatchPlan
from station.workflow.runner import BatchRunner, Phase

#: the rig clock runs this many times faster than the wall clock in the headless demo
HEADLESS_TIME_SCALE = 3.0
#: the ADC rate of the headless demo (samples per second of rig time)
HEADLESS_RATE_SPS = 250


def run_batch(bench, runner: BatchRunner, progress: Callable[[str], None] = lambda s: None) -> None:
    """Measure every remaining cut of ``runner``'s batch on ``bench``, accepting each one.

    A cut whose recording did not end "ok" is retaken once, then flagged with the reason.
    """
    stop = threading.Event()
    retakes: dict[str, int] = {}
    while not runner.finished:
        step = runner.step
        spec = runner.plan.profiles[step.index]
        if runner.phase is Phase.REVIEW:  # resumed on a recorded cut: only a good one counts
            if runner.review_problem() is None:
                runner.accept()
            else:
                runner.retake()
            continue
        _mount_and_tare(bench, runner, spec, step)
        runner.tared()
        t0 = time.monotonic()
        try:
            result = bench.record(runner, step, stop)
        except StationError:
            runner.recording_failed()
            raise
        runner.recorded(result.path, status=result.status, reason=result.reason)
        done, total = runner.progress
        progress(
            f"[{done + 1:>2}/{total}] {spec.title} cut {step.cut}: {result.samples} samples, "
            f"{result.cycles} cycles, {result.status} ({time.monotonic() - t0:.1f} s)"
        )
        if result.status == "ok":
            runner.accept()
        elif retakes.get(step.key, 0) < 1:
            retakes[step.key] = retakes.get(step.key, 0) + 1
            runner.retake()
        else:
            runner.flag(f"recording {result.status}: {result.reason}")


def _mount_and_tare(bench, runner: BatchRunner, spec, step, attempts: int = 3) -> None:
    """Mount the cut and tare; a tare refused as not quiet is tried again after mounting
    afresh (what a technician does: let go, wait, press Enter again)."""
    for attempt in range(attempts):
        bench.mount(runner.plan, spec, step.cut)
        if runner.phase is Phase.MOUNT:
            runner.mounted()
        try:
            bench.tare()
            return
        except CalibrationError:
            if attempt == attempts - 1:
                raise


def run_headless_demo(
    plan: BatchPlan,
    out_dir: str | Path,
    *,
    seed: int = 0,
    progress: Callable[[str], None] = lambda s: None,
) -> Path:
    """Run ``plan`` on a fresh virtual rig into ``out_dir/runs``; write ``out_dir/report``.

    Returns the report's main file. A batch already in ``out_dir`` is resumed, not redone.
    """
    from station.workflow.analysis import generate_report
    from station.workflow.bench import Bench
    from station.workflow.virtual import HEADLESS_PACE, VirtualBench

    out_dir = Path(out_dir)
    runs_dir = out_dir / "runs"
    started = time.monotonic()
    virtual = VirtualBench(seed=seed, time_scale=HEADLESS_TIME_SCALE, pace=HEADLESS_PACE)
    bench = Bench(runs_dir, virtual=virtual, operator=plan.operator, rate_sps=HEADLESS_RATE_SPS)
    try:
        identity = bench.connect(None)
        progress(f"virtual rig on {bench.port}: {identity}")
        runner = BatchRunner.open(plan, runs_dir)
        run_batch(bench, runner, progress)
    finally:
        bench.close()
    progress(f"{len(runner.accepted_runs())} runs in {runner.batch_dir}; writing the report…")
    report = generate_report(runner.batch_dir, out_dir / "report")
    progress(f"done in {time.monotonic() - started:.1f} s")
    return report
