"""Shared fixtures for the model tests: the sandbox reference curves (tests/data/reference)."""

from __future__ import annotations

import pytest

from sandbox_fixtures import FIXTURES, load_fixture


@pytest.fixture(params=FIXTURES, ids=lambda p: p.stem)
def sandbox_fixture(request) -> dict:
    return load_fixture(request.param)
