"""Live: the FD curve as it is measured, over the estimate of the mounted profile."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import Static

from station.ui.screens.base import StationScreen
from station.ui.widgets.fdplot import FDPlot
from station.ui.widgets.traces import PLOT_KEY, fmt_reading, trace_series


class LiveScreen(StationScreen):
    MODE = "live"
    CSS_PATH = "live.tcss"
    BINDINGS = [
        Binding("e", "toggle_estimate", "Estimate on/off"),
        Binding("z", "zoom", "Fit axes"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._show_estimate = True

    def compose_body(self) -> ComposeResult:
        yield Static("", id="live-state", classes="prompt")
        yield Static(PLOT_KEY, id="live-key", classes="hint")
        yield FDPlot(id="live-plot", xlim=(-0.5, 10.5))

    def on_mount(self) -> None:
        self.set_interval(0.25, self.repaint)
        self.repaint()

    def repaint(self) -> None:
        """Draw the newest snapshot; frames may be skipped, samples never (they are stored)."""
        if not self.is_attached or self.app.screen is not self:
            return
        trace = self.bench.trace()
        estimate = self.bench.mounted_estimate if self._show_estimate else None
        mounted = self.bench.mounted_label or "nothing mounted"
        self.query_one("#live-plot", FDPlot).show(trace_series(trace, estimate))
        self.query_one("#live-state", Static).update(
            f"{trace.state_label:<10} {mounted}   cycles {trace.cycles}   "
            f"{fmt_reading(trace.last_force_n, 'N')}  {fmt_reading(trace.last_disp_mm, 'mm')}   "
            f"{trace.samples} samples"
        )

    def action_toggle_estimate(self) -> None:
        self._show_estimate = not self._show_estimate
        self.repaint()

    def action_zoom(self) -> None:
        plot = self.query_one("#live-plot", FDPlot)
        plot.xlim = None if plot.xlim else (-0.5, 10.5)
        self.repaint()
