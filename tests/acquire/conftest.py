"""Every acquire test gets its own station config file."""

import pytest


@pytest.fixture(autouse=True)
def _station_config(tmp_path, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(tmp_path / "station.toml"))
