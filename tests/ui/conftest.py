"""Fixtures for the app tests: an isolated config, runs folder and the app builders."""

from __future__ import annotations

import pytest

from station.ui.app import StationApp
from station.workflow.bench import Bench
from station.workflow.demo import demo_plan


@pytest.fixture(autouse=True)
def _isolated_config(tmp_path, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(tmp_path / "config" / "station.toml"))


@pytest.fixture
def offline_app(tmp_path):
    """An app on a machine without serial ports and no rig: fully deterministic screens."""

    def make(start: str = "batch", plan=None) -> StationApp:
        bench = Bench(tmp_path / "runs", port_lister=lambda: [])
        return StationApp(bench, plan=plan or demo_plan(), start=start, connect=False)

    return make


@pytest.fixture
def quick_pilot(monkeypatch):
    """Pilot.press without its wait for an idle process.

    Pilot.press waits after each key until the process's CPU time stops advancing (at most
    1 s, twice per key); with the virtual rig's firmware running in this process it never
    does, so every key would cost two seconds. This press posts the same key event through
    the public API and lets the app handle it (``pilot.pause``, which also waits for the
    screen's pending messages); the tests then wait, with a deadline, for what the key does.
    """
    from textual import events
    from textual.pilot import Pilot

    async def press(self: Pilot, *keys: str) -> None:
        for key in keys:
            self.app.post_message(events.Key(key, key if len(key) == 1 else None))
            await self.pause(KEY_PAUSE_S)

    monkeypatch.setattr(Pilot, "press", press)


#: event-loop time given to the app after each key (it yields; nothing is asserted on it)
KEY_PAUSE_S = 0.02
