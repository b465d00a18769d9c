"""A one-profile batch folder on disk for the app's screens: real run files (RunWriter)
whose curves follow the estimate, and the batch state written by the real BatchRunner."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "reports"))
from report_runs import cycles_of  # noqa: E402  (the report tests' cycle generator)

from station.storage import RunWriter  # noqa: E402
from station.storage.layout import empty_rows  # noqa: E402
from station.workflow.analysis import cached_estimate  # noqa: E402
from station.workflow.demo import demo_plan  # noqa: E402
from station.workflow.runner import BatchRunner  # noqa: E402

RATE_SPS = 250.0


def one_profile_plan(cuts=2, name="layout"):
    plan = demo_plan(cuts=cuts, cycles=2, name=name)
    return plan.with_changes(profiles=plan.profiles[:1])


def _write(batch_dir, runner, step, mechanism, *, status, reason, seed):
    est = cached_estimate(mechanism)
    x, d, s = cycles_of(mechanism.travel_mm)
    curve = np.where(d >= 0, np.interp(x, est.d_mm, est.forward_n),
                     np.interp(x, est.d_mm, est.reverse_n))
    n = x.size if status == "ok" else x.size // 3  # an aborted run stops early
    rows = empty_rows(n)
    rows["time_s"] = np.arange(n) / RATE_SPS
    rows["seq"] = np.arange(n)
    rows["force_n"] = (curve + np.random.default_rng(seed).normal(0, 0.004, x.size))[:n]
    rows["disp_mm"] = x[:n]
    rows["direction"] = d[:n]
    rows["stroke"] = s[:n]
    w = RunWriter.create(Path(batch_dir).parent, sample=runner.sample_id(step), batch=runner.plan.name,
                         cut=step.cut, operator="tester", mechanism=mechanism,
                         firmware={"name": "station-rig", "version": "test"}, source="test",
                         durable=False)
    w.append(rows)
    w.close(status, reason, cycles=2 if status == "ok" else 0)
    return w.path


def make_batch(runs_dir, *, bad_last: str = "", decide_last: bool = True, cuts=2):
    """The batch's cuts recorded and accepted; with ``bad_last`` the last cut's run is stored
    with that status ("aborted") and, if ``decide_last``, accepted by an override."""
    plan = one_profile_plan(cuts=cuts)
    runner = BatchRunner.open(plan, runs_dir)
    mechanism = plan.profiles[0].build(plan.base_dir)
    for i, step in enumerate(runner.steps):
        last = i == len(runner.steps) - 1
        status = bad_last if last and bad_last else "ok"
        reason = "stopped by the operator after 0 cycles" if status != "ok" else ""
        runner.mounted()
        runner.tared()
        path = _write(runner.batch_dir, runner, step, mechanism, status=status, reason=reason,
                      seed=i)
        runner.recorded(path, status=status, reason=reason)
        if status == "ok":
            runner.accept()
        elif decide_last:
            runner.accept(override="the sample broke; kept to show it", by="tester")
    return runner
