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
