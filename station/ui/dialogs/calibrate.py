"""Guided two-point calibration: force with a known mass, displacement with two stops.

Each step says what to do with the rig, reads a quiet window of raw values in a worker, and
the last step asks the core to compute and store the calibration.
"""

from __future__ import annotations

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static

from station.errors import StationError
from station.ui.dialogs.message import dialog_css

STEPS = {
    "force": (
        ("Take every load off the force sensor, then press Enter.", None),
        ("Hang the known mass on the sensor, type its mass in grams, press Enter.", "200"),
    ),
    "displacement": (
        ("Push the slider against the first stop, type its position in mm, press Enter.", "0"),
        ("Push the slider against the second stop, type its position in mm, press Enter.", "10"),
    ),
}


class CalibrationDialog(ModalScreen[str | None]):
    """Returns the new calibration's summary, or None when cancelled."""

    DEFAULT_CSS = dialog_css("CalibrationDialog")
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, kind: str) -> None:
        super().__init__()
        self.kind = kind
        self._step = 0
        self._points: list[tuple[float, float | None]] = []

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(f"Calibrate {self.kind}: step 1 of 2", id="cal-title", classes="title")
            yield Static("", id="cal-text")
            yield Input(id="cal-value")
            with Horizontal():
                yield Button("Cancel", id="cancel")
                yield Button("Read", variant="primary", id="read")

    def on_mount(self) -> None:
        self._show_step()

    def _show_step(self) -> None:
        text, default = STEPS[self.kind][self._step]
        self.query_one("#cal-title", Label).update(
            f"Calibrate {self.kind}: step {self._step + 1} of 2"
        )
        self.query_one("#cal-text", Static).update(text)
        value = self.query_one("#cal-value", Input)
        value.display = default is not None
        value.value = default or ""
        if default is not None:
            value.focus()
        else:
            self.query_one("#read", Button).focus()

    def on_input_submitted(self) -> None:
        self._read()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "read":
            self._read()
        else:
            self.dismiss(None)

    def action_cancel(self) -> None:
        self.dismiss(None)

    def _read(self) -> None:
        _, default = STEPS[self.kind][self._step]
        nominal = None
        if default is not None:
            try:
                nominal = float(self.query_one("#cal-value", Input).value)
            except ValueError:
                self.notify("Type a number.", severity="warning")
                return
        self.query_one("#read", Button).disabled = True
        self.query_one("#cal-text", Static).update("Reading… keep the rig still.")
        self.capture(nominal)

    @work(thread=True, exclusive=True, exit_on_error=False)
    def capture(self, nominal: float | None) -> None:
        bench = self.app.bench
        try:
            raw = bench.capture(self.kind, nominal)
            self._points.append((raw, nominal))
            if len(self._points) < 2:
                self.app.call_from_thread(self._next)
                return
            summary = bench.calibrate(self.kind, self._points)
        except StationError as exc:
            self._points = self._points[: self._step]
            self.app.call_from_thread(self._failed, exc)
            return
        self.app.call_from_thread(self._done, summary)

    def _next(self) -> None:
        self._step = 1
        self.query_one("#read", Button).disabled = False
        self._show_step()

    def _failed(self, exc: StationError) -> None:
        self.query_one("#read", Button).disabled = False
        self._show_step()
        self.app.show_error(exc)

    def _done(self, summary: str) -> None:
        self.notify(summary, title="Calibration saved")
        self.dismiss(summary)
