"""The one-line rig status shown under the navigation bar on every screen."""

from __future__ import annotations

from textual.widgets import Static


class RigStatus(Static):
    """Follows the app's ``rig_text`` and ``rig_state`` (connected: green, lost: red)."""

    DEFAULT_CSS = """
    RigStatus { height: 1; width: 1fr; color: $text-muted; padding: 0 1; }
    RigStatus.-connected { color: $success; }
    RigStatus.-lost { color: $error; }
    """

    def on_mount(self) -> None:
        self.watch(self.app, "rig_text", self._text)
        self.watch(self.app, "rig_state", self._state)

    def _text(self, text: str) -> None:
        self.update(text)

    def _state(self, state: str) -> None:
        self.set_class(state == "connected", "-connected")
        self.set_class(state == "lost", "-lost")
