"""Benchmark: ``station runs`` over an archive of run files, without and with the summary index.

``python -m station.bench runs [--count 10000] [--dir DIR]`` makes ``count`` real run files with
the :class:`~station.storage.RunWriter` (200 rows each, 20 batch folders; kept in ``DIR`` for the
next time when given, else in a temporary folder), then times the ``station runs`` command:

- cold: no index (every file opened; the index is built),
- warm: with the index,
- after changes: 100 files re-noted, 10 damaged in place, 10 removed (those are read again),
- warm again,
- the app's Runs screen (headless, driven by Pilot): from the key press to a full table.

Each listing after a change is checked against a full read of every file. Targets on the
2-core lab machine: warm <= 2 s, cold <= 15 s for 10,000 files. The page cache is not dropped
(that needs root and disturbs everyone on the machine): "cold" means "without an index".
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def make_archive(root: Path, count: int) -> float:
    """Fill ``root`` up to ``count`` run files; returns the seconds it took."""
    import numpy as np

    from station.storage import RunWriter
    from station.storage.layout import empty_rows
    from station.storage.listing import run_files

    have = len(run_files(root)) if root.exists() else 0
    rows = empty_rows(200)
    rows["time_s"] = np.arange(200) * 0.004
    rows["disp_mm"] = np.linspace(0, 10, 200)
    t0 = time.perf_counter()
    for i in range(have, count):
        with RunWriter.create(root, sample=f"S{i:05d}", batch=f"batch{i % 20:02d}", cut=1 + i % 5,
                              operator="bench", source="bench", durable=False) as w:
            w.append(rows)
    return time.perf_counter() - t0


CPU_S: list[float] = []  # CPU seconds of each timed ``station runs`` (the machine may be shared)


def _station_runs(root: Path, *extra: str) -> tuple[float, str]:
    import resource

    def cpu() -> float:
        use = resource.getrusage(resource.RUSAGE_CHILDREN)
        return use.ru_utime + use.ru_stime

    t0, c0 = time.perf_counter(), cpu()
    done = subprocess.run([sys.executable, "-m", "station", "runs", str(root), *extra],
                          capture_output=True, text=True, check=True)
    CPU_S.append(cpu() - c0)
    return time.perf_counter() - t0, done.stdout


def _runs_screen(root: Path, expected: int) -> float:
    """Seconds from pressing 4 (the Runs screen) until its table holds ``expected`` rows."""
    import asyncio

    from textual.widgets import DataTable

    from station.ui.app import StationApp
    from station.workflow.bench import Bench
    from station.workflow.demo import demo_plan

    async def drive() -> float:
        app = StationApp(Bench(root, port_lister=lambda: []), plan=demo_plan(), start="batch", connect=False)
        async with app.run_test(size=(120, 40)) as pilot:
            t0 = time.perf_counter()
            await pilot.press("4")
            deadline = t0 + 300
            while True:
                screen = app.screen
                if type(screen).__name__ == "RunsScreen" and screen.query_one("#runs", DataTable).row_count >= expected:
                    return time.perf_counter() - t0
                if time.perf_counter() > deadline:
                    raise TimeoutError(f"the Runs screen did not show {expected} runs within 300 s")
                await pilot.pause(0.01)

    return asyncio.run(drive())


def _full_read_json(root: Path) -> list[dict]:
    from station.storage.listing import list_runs

    return [{**i.__dict__, "path": str(i.path)} for i in list_runs(root, use_index=False)]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m station.bench runs")
    parser.add_argument("--count", type=int, default=10_000)
    parser.add_argument("--dir", type=Path, default=None, help="keep the archive here (reused next time)")
    args = parser.parse_args(argv)

    from station.storage import set_run_note
    from station.storage.index import INDEX_NAME, SETTLE_S
    from station.storage.listing import run_files

    with tempfile.TemporaryDirectory(prefix="station-bench-runs-") as tmp:
        root = args.dir or Path(tmp) / "runs"
        made = make_archive(root, args.count)
        files = run_files(root)
        print(f"station runs over {len(files)} run files in {root} (made in {made:.0f} s)")
        time.sleep(SETTLE_S)  # files younger than this are re-read until they settle
        (root / INDEX_NAME).unlink(missing_ok=True)
        cold, _ = _station_runs(root)
        warm, _ = _station_runs(root)
        print(f"  cold (no index)      {cold:6.2f} s   (target <= 15 s; CPU {CPU_S[0]:.2f} s)")
        print(f"  warm (index)         {warm:6.2f} s   (target <= 2 s; CPU {CPU_S[1]:.2f} s)")
        for k, path in enumerate(files[:100]):
            set_run_note(path, f"bench note {k}", flagged=k % 2 == 0)
        for path in files[100:110]:
            with open(path, "r+b") as fh:
                fh.write(b"\0" * 8)
        for path in files[110:120]:
            os.unlink(path)
        changed, out = _station_runs(root, "--json")
        listed = [json.loads(line) for line in out.splitlines()]
        ok = listed == _full_read_json(root)
        print(f"  after changes        {changed:6.2f} s   (100 re-noted, 10 damaged, 10 removed;"
              f" equal to a full read: {'yes' if ok else 'NO'}; CPU {CPU_S[2]:.2f} s)")
        time.sleep(SETTLE_S)
        again, _ = _station_runs(root)
        print(f"  warm again           {again:6.2f} s   (CPU {CPU_S[3]:.2f} s)")
        screen = _runs_screen(root, len(listed))
        print(f"  app Runs screen      {screen:6.2f} s   (pressing 4 until the table shows all {len(listed)} runs; warm)")
        return 0 if ok else 1
