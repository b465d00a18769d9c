"""Acquire tests: their own station config file, and the virtual-rig helpers of tests/fake_rig."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fake_rig"))

from fake_rig import rig_factory, sim_factory  # noqa: E402,F401  (pytest fixtures)


@pytest.fixture(autouse=True)
def _station_config(tmp_path, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(tmp_path / "station.toml"))
