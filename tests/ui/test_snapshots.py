"""Snapshots of the main screens at 80x24 and 120x40 (no rig connected: nothing moves,
nothing random).

Update after a deliberate change with ``pytest tests/ui/test_snapshots.py --snapshot-update``
and look at the SVGs in ``tests/ui/__snapshots__``.
"""

import pytest

SCREENS = ["rig", "batch", "live", "runs", "springs", "compare", "report"]
SIZES = [(80, 24), (120, 40)]


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("screen", SCREENS)
def test_screen(snap_compare, offline_app, screen, size):
    assert snap_compare(offline_app(start=screen), terminal_size=size, press=["_"])


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_help(snap_compare, offline_app, size):
    assert snap_compare(offline_app(), terminal_size=size, press=["question_mark", "_"])
