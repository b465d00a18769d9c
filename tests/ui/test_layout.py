"""The app at 80x24 and up, on a batch folder on disk (real run files, real batch state):
the Runs table keeps the columns that tell runs apart, Compare opens a finished batch, a
resumed bad cut shows its curve and why it does not count. Snapshots at 80x24 and 120x40."""

from __future__ import annotations

import asyncio
import time

import pytest
from textual.widgets import DataTable

from batch_files import make_batch
from station.ui.app import StationApp
from station.workflow.bench import Bench

SIZES = [(80, 24), (120, 40)]
size_ids = lambda s: f"{s[0]}x{s[1]}"  # noqa: E731


def _offline(runs, start, plan=None):
    bench = Bench(runs, port_lister=lambda: [])
    return StationApp(bench, plan=plan, start=start, connect=False)


async def _until(pilot, condition, what, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        await pilot.pause(0.05)
    raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")


async def _runs_listed(pilot):
    table = pilot.app.screen.query_one("#runs", DataTable)
    await _until(pilot, lambda: table.row_count == 2, "the two runs listed")


async def _compared(pilot):
    table = pilot.app.screen.query_one("#cmp-table", DataTable)
    title = pilot.app.screen.query_one("#cmp-title")
    await _until(pilot, lambda: table.row_count > 0 and "computing" not in str(title.render()),
                 "the metrics table")
    for _ in range(5):  # the table sizes its columns to the new rows over the next refreshes
        await pilot.pause(0.1)


async def _reviewing(pilot):
    detail = pilot.app.screen.query_one("#detail")
    await _until(pilot, lambda: "samples" in str(detail.render()), "the review summary")


@pytest.mark.parametrize("size", SIZES, ids=size_ids)
def test_runs_table_keeps_profile_cut_and_status_visible(tmp_path, size):
    runs = tmp_path / "runs"
    make_batch(runs, bad_last="aborted")
    asyncio.run(_runs_table(runs, size))


async def _runs_table(runs, size):
    app = _offline(runs, "runs")
    async with app.run_test(size=size) as pilot:
        await _runs_listed(pilot)
        table = app.screen.query_one("#runs", DataTable)
        columns = table.ordered_columns
        assert [str(c.label) for c in columns[:3]] == ["Profile", "Cut", "Status"]
        shown = sum(c.get_render_width(table) for c in columns[:3])
        assert shown <= table.size.width, (shown, table.size.width)
        rows = [table.get_row_at(i) for i in range(table.row_count)]
        assert [[str(c) for c in r[:3]] for r in rows] == [["A-bumps", "1", "ok ✓"],
                                         ["A-bumps", "2", "aborted ✓ override"]]
        table.move_cursor(row=1)
        await pilot.press("enter")  # open the overridden run: its metadata says why it counts
        meta = app.screen.query_one("#run-meta")
        await _until(pilot, lambda: "override" in str(meta.render()), "the run's metadata")
        text = str(meta.render())
        assert "kept by override (aborted run): the sample broke; kept to show it" in text
        assert "tester" in text


@pytest.mark.parametrize("size", SIZES, ids=size_ids)
def test_runs_snapshot(snap_compare, tmp_path, size):
    runs = tmp_path / "runs"
    make_batch(runs, bad_last="aborted")
    assert snap_compare(_offline(runs, "runs"), terminal_size=size, run_before=_runs_listed)


@pytest.mark.parametrize("size", SIZES, ids=size_ids)
def test_compare_opens_a_finished_batch(snap_compare, tmp_path, size):
    runs = tmp_path / "runs"
    make_batch(runs)
    assert snap_compare(_offline(runs, "compare"), terminal_size=size, run_before=_compared)


@pytest.mark.parametrize("size", SIZES, ids=size_ids)
def test_compare_plot_has_a_key_with_the_estimate(snap_compare, tmp_path, size):
    runs = tmp_path / "runs"
    make_batch(runs)

    async def plotted(pilot):
        await _compared(pilot)
        key = str(pilot.app.screen.query_one("#cmp-key").render())
        assert "cut 1" in key and "cut 2" in key and "estimate" in key
        await pilot.press("p")

    assert snap_compare(_offline(runs, "compare"), terminal_size=size, run_before=plotted)


@pytest.mark.parametrize("size", SIZES, ids=size_ids)
def test_resumed_bad_cut_review(snap_compare, tmp_path, size):
    """An aborted cut resumed in review: its curve, its summary and why it does not count."""
    runs = tmp_path / "runs"
    runner = make_batch(runs, bad_last="aborted", decide_last=False)
    app = _offline(runs, "batch", plan=runner.plan)

    async def resumed(pilot):
        await pilot.press("enter")  # the plan on screen was started before: Enter resumes it
        await _reviewing(pilot)
        prompt = str(pilot.app.screen.query_one("#prompt").render())
        assert "not a good cut: the run is aborted" in prompt

    assert snap_compare(app, terminal_size=size, run_before=resumed)


def test_one_precision_per_row():
    from station.ui.screens.compare import _fmt, row_decimals

    decimals = row_decimals([2.5, 2.52, None, 2.51])
    assert [_fmt(v, decimals) for v in (2.5, 2.52, None)] == ["2.50", "2.52", "–"]
    assert row_decimals([10.0, 9.96]) == 1
    assert row_decimals([-0.009, -0.0104]) == 4
    assert row_decimals([0.0, 0.0]) == 2


def test_long_paths_are_shortened_whole():
    from station.ui.widgets.paths import short_path

    long = "/var/lab/station-data/2026/runs/week-12/A-bumps_cut1_20261218T235732Z.h5"
    text = short_path(long, 40)
    assert text.endswith("/A-bumps_cut1_20261218T235732Z.h5") and text.startswith("/var/…/")
    assert short_path("/var/lab/x.h5", 40) == "/var/lab/x.h5"


def test_compare_names_a_damaged_cut_and_shows_the_others(tmp_path):
    """Issue 10: a damaged run file among a batch's cuts is one line, and Compare carries on."""
    runs = tmp_path / "runs"
    runner = make_batch(runs, cuts=3)
    damaged = sorted(runner.batch_dir.glob("*.h5"))[1]
    damaged.write_bytes(damaged.read_bytes()[: damaged.stat().st_size // 2])  # truncated
    asyncio.run(_compare_with_damage(runs, damaged.name))


async def _compare_with_damage(runs, damaged_name):
    app = _offline(runs, "compare")
    async with app.run_test(size=(120, 40)) as pilot:
        await _compared(pilot)
        table = pilot.app.screen.query_one("#cmp-table", DataTable)
        assert [str(c.label) for c in table.ordered_columns] == ["Metric", "cut 1", "cut 3", "mean", "CV (%)"]
        flags = str(pilot.app.screen.query_one("#cmp-flags").render())
        assert "cut 2 left out" in flags and damaged_name in flags, flags
