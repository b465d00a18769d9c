"""Compare: the cuts of one profile against the estimate, with the metrics and flags."""

from __future__ import annotations

import math

import numpy as np
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import DataTable, Static

from station.ui.screens.base import StationScreen
from station.ui.widgets.fdplot import FDPlot, Series
from station.ui.widgets.traces import estimate_series

CUT_COLORS = ("cyan", "magenta", "blue+", "green+", "red+")


def _fmt(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.3g}"


class CompareScreen(StationScreen):
    MODE = "compare"
    CSS_PATH = "compare.tcss"
    BINDINGS = [
        Binding("left_square_bracket", "profile(-1)", "Prev profile"),
        Binding("right_square_bracket", "profile(1)", "Next profile"),
        Binding("p", "toggle_plot", "Table/plot"),
        Binding("f5", "reload", "Recompute"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._index = 0

    def compose_body(self) -> ComposeResult:
        yield Static("", id="cmp-title", classes="prompt")
        with Vertical(id="cmp-body"):
            yield DataTable(id="cmp-table", zebra_stripes=True)
            yield FDPlot(id="cmp-plot", classes="-hidden")
            yield Static("", id="cmp-flags", classes="hint")

    def on_mount(self) -> None:
        self.action_reload()

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        if self.is_mounted:
            self.action_reload()

    def action_toggle_plot(self) -> None:
        """At 80 columns the metrics table and the curves take turns."""
        self.query_one("#cmp-table").toggle_class("-hidden")
        self.query_one("#cmp-plot").toggle_class("-hidden")

    def action_profile(self, delta: int) -> None:
        plan = self.app.plan
        if plan:
            self._index = (self._index + delta) % len(plan.profiles)
            self.action_reload()

    def action_reload(self) -> None:
        runner = self.app.runner
        title = self.query_one("#cmp-title", Static)
        if runner is None:
            title.update("No batch running: start or resume one on the Batch screen (2).")
            return
        spec = runner.plan.profiles[self._index % len(runner.plan.profiles)]
        title.update(f"Profile {spec.title}: computing…   ([ ] other profiles)")
        self.compute(spec.label)

    @work(thread=True, exclusive=True, exit_on_error=False, group="compare")
    def compute(self, label: str) -> None:
        from station.errors import StationError
        from station.workflow.analysis import compare_profile

        try:
            summary = compare_profile(self.app.runner, label)
        except StationError as exc:
            self.app.call_from_thread(self._empty, label, str(exc))
            return
        self.app.call_from_thread(self._show, summary)

    def _empty(self, label: str, why: str) -> None:
        self.query_one("#cmp-title", Static).update(f"Profile {label}: {why}   ([ ] other profiles)")
        self.query_one("#cmp-table", DataTable).clear(columns=True)
        self.query_one("#cmp-flags", Static).update("")
        self.query_one("#cmp-plot", FDPlot).show([])

    def _show(self, summary) -> None:
        self.query_one("#cmp-title", Static).update(
            f"Profile {summary.name}: {summary.n_cuts} cuts vs estimate   ([ ] other profiles)"
        )
        table = self.query_one("#cmp-table", DataTable)
        table.clear(columns=True)
        table.add_column("Metric", width=20)
        table.add_columns(*(c.label for c in summary.cuts), "mean", "CV")
        for stat in summary.stats:
            if all(v is None for v in stat.values):
                continue
            unit = f" ({stat.unit})" if stat.unit else ""
            table.add_row(
                f"{stat.label}{unit}", *(_fmt(v) for v in stat.values), _fmt(stat.mean),
                "–" if stat.cv is None else f"{100 * stat.cv:.0f}%",
            )
        flags = list(summary.flags) + [d.message for d in summary.deviations]
        self.query_one("#cmp-flags", Static).update(
            "\n".join(f"⚑ {f}" for f in flags) if flags else "No flags: the cuts agree."
        )
        series = estimate_series(summary.estimate) if summary.estimate is not None else []
        for i, cut in enumerate(summary.cuts):
            series.append(
                Series(np.asarray(cut.press.d_mm), np.asarray(cut.press.force_n), cut.label,
                       CUT_COLORS[i % len(CUT_COLORS)])
            )
        self.query_one("#cmp-plot", FDPlot).show(series)
