"""Fixtures of the report tests."""

import pytest
from report_runs import mechanism_batch, spring_batch


@pytest.fixture
def batch_dir(tmp_path):
    runs = tmp_path / "runs"
    mechanism_batch(runs)
    spring_batch(runs)
    return runs / "b1"
