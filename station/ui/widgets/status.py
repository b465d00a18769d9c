"""The one-line rig status shown under the navigation bar on every screen."""

from __future__ import annotations

from textual.reactive import reactive
from textual.widgets import Static


class RigStatus(Static):
    """'Rig: <port> <firmware>' or 'Rig: not connected', refreshed by the app."""

    DEFAULT_CSS = """
    RigStatus { height: 1; width: 1fr; color: $text-muted; padding: 0 1; }
    RigStatus.-connected { color: $success; }
    RigStatus.-lost { color: $error; }
    """

    text: reactive[str] = reactive("Rig: not connected")

    def render(self) -> str:
        return self.text
