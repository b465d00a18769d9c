"""Snapshots of the main screens at 80x24 (no rig connected: nothing moves, nothing random).

Update after a deliberate change with ``pytest tests/ui/test_snapshots.py --snapshot-update``
and look at the SVGs in ``tests/ui/__snapshots__``.
"""

import pytest

SCREENS = ["rig", "batch", "live", "runs", "springs", "compare", "report"]


@pytest.mark.parametrize("screen", SCREENS)
def test_screen(snap_compare, offline_app, screen):
    assert snap_compare(offline_app(start=screen), terminal_size=(80, 24), press=["_"])


def test_help(snap_compare, offline_app):
    assert snap_compare(offline_app(), terminal_size=(80, 24), press=["question_mark", "_"])
