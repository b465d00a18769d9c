"""The Runs screen lists the runs folder (through its summary index) and lists it again on return."""

from __future__ import annotations

import asyncio
import os
import time

import numpy as np

from station.storage import RunWriter, set_run_note
from station.storage.layout import empty_rows
from station.ui.app import StationApp
from station.workflow.bench import Bench
from station.workflow.demo import demo_plan

LONG_AGO_NS = int((time.time() - 3600) * 1e9)


def _write(runs, sample):
    with RunWriter.create(runs, sample=sample, batch="b") as w:
        rows = empty_rows(4)
        rows["time_s"] = np.arange(4) * 0.01
        w.append(rows)
    os.utime(w.path, ns=(LONG_AGO_NS, LONG_AGO_NS))  # settled, so the index keeps it
    return w.path


async def _until(pilot, condition, what, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        await pilot.pause(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _rows(app):
    table = app.screen.query_one("#runs")
    return [tuple(str(c) for c in table.get_row_at(i)) for i in range(table.row_count)]


def test_the_runs_screen_lists_again_on_return(tmp_path):
    asyncio.run(_test_the_runs_screen_lists_again_on_return(tmp_path))


async def _test_the_runs_screen_lists_again_on_return(tmp_path):
    runs = tmp_path / "runs"
    first = _write(runs, "first")
    app = StationApp(Bench(runs, port_lister=lambda: []), plan=demo_plan(), start="batch", connect=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("4")
        await _until(pilot, lambda: type(app.screen).__name__ == "RunsScreen" and len(_rows(app)) == 1,
                     what="the first run listed")
        assert (runs / ".station-index.json").exists()
        await pilot.press("2")
        _write(runs, "second")
        set_run_note(first, "chipped", flagged=True)  # changed after indexing
        await pilot.press("4")
        await _until(pilot, lambda: len(_rows(app)) == 2 and any("⚑" in r[2] for r in _rows(app)),
                     what="both runs listed, the first one flagged")
        assert sorted(r[0] for r in _rows(app)) == ["first", "second"]  # the Profile column
