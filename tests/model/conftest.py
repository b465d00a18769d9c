"""Shared fixtures for the model tests: the sandbox reference curves (tests/data/reference)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "reference"
#: Named, not globbed: a missing curve fails its tests (FileNotFoundError), never skips them.
FIXTURES = [REFERENCE / "fixture_flat__spring_on.json", REFERENCE / "fixture_triangle_bump__spring_off.json"]


def load_fixture(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(params=FIXTURES, ids=lambda p: p.stem)
def sandbox_fixture(request) -> dict:
    return load_fixture(request.param)
