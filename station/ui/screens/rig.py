"""Rig: ports, the device identity, live readouts, tare, calibration, wire statistics."""

from __future__ import annotations

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import OptionList, Static
from textual.widgets.option_list import Option

from station.ui.dialogs.calibrate import CalibrationDialog
from station.ui.screens.base import StationScreen


class RigScreen(StationScreen):
    MODE = "rig"
    CSS_PATH = "rig.tcss"
    BINDINGS = [
        Binding("t", "tare", "Tare"),
        Binding("c", "calibrate('force')", "Cal. force"),
        Binding("d", "calibrate('displacement')", "Cal. disp."),
        Binding("p", "scan", "Rescan ports"),
    ]

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="rig-body"):
            with Vertical(id="ports-pane"):
                yield Static("Serial ports", classes="panel-title")
                yield OptionList(id="ports")
                yield Static("Enter connects to the selected port.", classes="hint")
            with Vertical(id="device-pane"):
                yield Static("", id="identity")
                yield Static("", id="readout")
                yield Static("", id="wire")
                yield Static("", id="calibration", classes="hint")

    def on_mount(self) -> None:
        self.watch(self.app, "rig_state", lambda _: self.rig_changed())
        self.action_scan()
        self.set_interval(0.25, self.update_readouts)
        self.update_readouts()

    def rig_changed(self) -> None:
        if self.is_mounted:
            self.query_one("#identity", Static).update(self.bench.identity_text())
            self.query_one("#calibration", Static).update(self.bench.calibration_text())

    def update_readouts(self) -> None:
        if self.app.screen is not self:
            return
        r = self.bench.readout()
        if not r.connected:
            self.query_one("#readout", Static).update(
                "Not connected. Pick the rig's port on the left and press Enter."
            )
            self.query_one("#wire", Static).update("")
            return
        self.query_one("#readout", Static).update(
            f"[b]Force[/b]         {r.force_n:8.3f} N      (tare {r.tare_n:+.3f} N)\n"
            f"[b]Displacement[/b]  {r.disp_mm:8.3f} mm\n"
            f"[dim]raw: force {r.raw_force} · wiper {r.raw_wiper} · supply {r.raw_supply}[/dim]"
        )
        self.query_one("#wire", Static).update(
            f"[b]Wire[/b]  {r.rate_sps:6.1f} samples/s · {r.frames} frames · "
            f"{r.corrupt} corrupt · {r.missing} missing · {r.resets} resets"
        )

    @work(thread=True, exclusive=True, exit_on_error=False, group="ports")
    def action_scan(self) -> None:
        ports = self.bench.ports()
        self.app.call_from_thread(self._show_ports, ports)

    def _show_ports(self, ports) -> None:
        options = self.query_one("#ports", OptionList)
        options.clear_options()
        for device, description in ports:
            options.add_option(Option(f"{device}\n[dim]{description}[/dim]", id=device))
        if not ports:
            options.add_option(Option("[dim]no serial ports found[/dim]", id="", disabled=True))
        else:
            options.highlighted = 0
        options.focus()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        if event.option.id:
            self.app.open_rig(event.option.id)

    @work(thread=True, exclusive=True, exit_on_error=False, group="tare")
    def action_tare(self) -> None:
        offset = self.bench.tare()
        self.app.call_from_thread(self.notify, f"Force zeroed (offset {offset:+.3f} N).", title="Tare")

    def action_calibrate(self, kind: str) -> None:
        if not self.bench.readout().connected:
            self.notify("Connect the rig first.", severity="warning")
            return
        self.app.push_screen(CalibrationDialog(kind), lambda _: self.rig_changed())
