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
    """Pilot waits after each key until the process is idle (at most 1 s). With the virtual
    rig's firmware running in this process the process is never idle, so every key would
    cost the full second: bound that wait at a few event-loop ticks instead."""
    import textual._wait
    import textual.app
    import textual.pilot

    original = textual._wait.wait_for_idle

    async def brief_idle(min_sleep: float = 0.0, max_sleep: float = 1) -> None:
        await original(min_sleep, min(max_sleep, 0.02))

    monkeypatch.setattr(textual.pilot, "wait_for_idle", brief_idle)
    monkeypatch.setattr(textual.app, "wait_for_idle", brief_idle)
