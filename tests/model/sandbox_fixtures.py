"""The sandbox reference curves the model tests compare against (tests/data/reference).

A module of its own (not the conftest): with the test folders on sys.path, ``conftest`` names
whichever folder's conftest was imported last.
"""

from __future__ import annotations

import json
from pathlib import Path

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "reference"
#: Named, not globbed: a missing curve fails its tests (FileNotFoundError), never skips them.
FIXTURES = [REFERENCE / "fixture_flat__spring_on.json", REFERENCE / "fixture_triangle_bump__spring_off.json"]


def load_fixture(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))
