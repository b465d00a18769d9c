"""An error in a screen's worker is shown (Worker.StateChanged does not bubble to the app, so
without the screens' handler it went unseen): a tare the station refuses, on the Batch screen."""

from __future__ import annotations

import asyncio
import time


async def _until(pilot, condition, what, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        await pilot.pause(0.05)
    raise AssertionError(f"timed out waiting for {what} (notes: {[n.message for n in pilot.app._notifications]})")


def test_a_refused_tare_on_the_batch_screen_is_shown(offline_app):
    asyncio.run(_refused_tare(offline_app()))


async def _refused_tare(app):
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # start the batch: mount, tare (no rig: refused), record
        errors = lambda: [n for n in app._notifications if n.severity == "error"]  # noqa: E731
        await _until(pilot, lambda: errors(), "the refused tare's error")
        (note,) = errors()
        assert "not connected" in note.message and "\n" not in note.message
        await _until(pilot, lambda: "press Enter" in str(app.screen.query_one("#prompt").render()),
                     "the batch to ask for Enter again")
