"""Every committed run file of every schema version still loads (tests/data/runs/)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from station.storage import load_run
from station.storage import layout

DATA = Path(__file__).resolve().parents[1] / "data" / "runs"
FILES = sorted(DATA.glob("station-run-v*.h5"))


def test_there_is_a_fixture_for_every_readable_version():
    versions = {int(p.stem.rsplit("v", 1)[1]) for p in FILES}
    assert versions == set(layout.READABLE_VERSIONS)


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_committed_run_file_loads(path):
    run = load_run(path)
    assert run.meta["schema"] == "station-run"
    assert run.meta["status"] == "ok" and len(run.data) > 0
    assert list(run.data.columns) == list(layout.COLUMN_NAMES)
    assert np.all(np.diff(run.data["seq"]) == 1)
    assert set(run.data["direction"].unique()) <= {-1, 0, 1}
    assert run.meta["calibration"]["force"]["slope_n_per_v"] == -4.9
    assert run.mechanism is not None and run.mechanism.left.points
