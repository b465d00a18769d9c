"""The one-line list of screens at the top, with the key that opens each."""

from __future__ import annotations

from textual.widgets import Static

#: (mode name, key, label), in the order of the bench workflow
SCREENS: tuple[tuple[str, str, str], ...] = (
    ("rig", "1", "Rig"),
    ("batch", "2", "Batch"),
    ("live", "3", "Live"),
    ("runs", "4", "Runs"),
    ("springs", "5", "Springs"),
    ("compare", "6", "Compare"),
    ("report", "7", "Report"),
)


SCREEN_HELP: dict[str, str] = {
    "rig": "Ports, device identity, live readouts, tare and calibration, wire statistics",
    "batch": "Plan and run a batch: mount, tare, record, review, next",
    "live": "The FD curve as it is measured, over the estimate",
    "runs": "Browse and filter the runs; open one (plot, metadata, notes)",
    "springs": "Characterize a spring: three samples, fits and the correction factor",
    "compare": "A profile's cuts against the estimate: metrics and flags",
    "report": "Write the batch report and see where it is",
}


class NavBar(Static):
    """Shows every screen with its number key, the current one highlighted."""

    DEFAULT_CSS = """
    NavBar { height: 1; width: 1fr; background: $panel; color: $text-muted; }
    """

    def __init__(self, current: str, **kwargs) -> None:
        super().__init__(self._text(current), **kwargs)

    @staticmethod
    def _text(current: str) -> str:
        """Markup: each screen's key and name, clickable (the mouse is optional, not absent)."""
        parts = []
        for mode, key, label in SCREENS:
            style = "bold reverse" if mode == current else ""
            parts.append(
                f"[@click=app.switch_mode('{mode}')][{('bold ' + style).strip()}] {key} [/]"
                + (f"[{style}]{label} [/]" if style else f"{label} ") + "[/]"
            )
        return "".join(parts)
