"""Shared fixtures for the model tests: the sandbox reference curves."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REFERENCE = Path(__file__).resolve().parents[3] / "shared" / "reference"
FIXTURES = sorted(REFERENCE.glob("fixture_*.json"))


def load_fixture(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(params=FIXTURES, ids=lambda p: p.stem)
def sandbox_fixture(request) -> dict:
    if not request.param.exists():
        pytest.skip("reference fixtures not available")
    return load_fixture(request.param)
