"""A starved process misses a press: the virtual hand presses again, as a technician would,
until the recording has its cycles (the rig's clock is the wall's, so a stall of the process
during a stroke leaves that stroke unsampled; with a hand that stopped after its planned
cycles the recording then waited for a press that never came)."""

from __future__ import annotations

import asyncio
import time

from test_flows import _app, _one_profile, _recording_samples, _reviewing, _until

from station.storage.reader import load_run


def test_a_press_missed_by_a_stalled_process_is_pressed_again(tmp_path, quick_pilot):
    asyncio.run(_missed_press(tmp_path / "runs"))


async def _missed_press(runs):
    app = _app(runs, plan=_one_profile(name="stalled"))
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("enter")
        await _until(pilot, lambda: _recording_samples(app) > 5, what="a recording under way")
        # One C call holds the GIL: every thread of this process (the emulated firmware, the
        # acquisition, the app) stands still while the hand's lead-in and first press go by.
        began = time.monotonic()
        sum(range(80_000_000))
        stalled_s = time.monotonic() - began
        await _until(pilot, lambda: _reviewing(app), timeout_s=90,
                     what=f"cut 1 recorded after a {stalled_s:.1f} s stall")
    (path,) = (runs / "stalled").glob("*.h5")
    run = load_run(path)
    assert run.status == "ok", run.meta.get("status_reason")
    assert int(run.meta["cycles"]) == 1
