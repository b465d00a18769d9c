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
from station.ui.widgets.traces import ESTIMATE_COLORS, estimate_series
from station.ui.text import cell, markup

CUT_COLORS = ("cyan", "magenta", "blue+", "green+", "red+")


def _finite(value) -> bool:
    return value is not None and not (isinstance(value, float) and not math.isfinite(value))


def row_decimals(values, significant: int = 3) -> int:
    """Decimals that give the row's largest value ``significant`` digits, the same for every
    value of the row (2.50 next to 2.52, never 2.5)."""
    finite = [abs(float(v)) for v in values if _finite(v) and v != 0]
    if not finite:
        return 2
    magnitude = math.floor(math.log10(max(finite)))
    return max(0, min(4, significant - 1 - magnitude))


def _fmt(value, decimals: int) -> str:
    return f"{float(value):.{decimals}f}" if _finite(value) else "–"


class CompareScreen(StationScreen):
    MODE = "compare"
    CSS_PATH = "compare.tcss"
    BINDINGS = [
        Binding("left_square_bracket", "profile(-1)", "Prev profile"),
        Binding("right_square_bracket", "profile(1)", "Next profile"),
        Binding("p", "toggle_plot", "Table/plot"),
        Binding("b", "pick_batch", "Batch…"),
        Binding("f5", "reload", "Recompute"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._index = 0
        self._batch = None
        """The batch shown when none is running: a read-only view of a batch folder."""

    def compose_body(self) -> ComposeResult:
        yield Static("", id="cmp-title", classes="prompt")
        yield Static("", id="cmp-key", classes="hint")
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

    @property
    def batch(self):
        """The running batch, else the one picked (the most recent by default)."""
        runner = self.app.runner
        if runner is not None:
            return runner
        if self._batch is None:
            from station.errors import StationError
            from station.workflow.runner import BatchRunner

            for info in BatchRunner.find_batches(self.app.runs_dir):
                try:
                    self._batch = BatchRunner.view(info.path)
                    break
                except StationError:
                    continue
        return self._batch

    def action_pick_batch(self) -> None:
        from station.ui.dialogs.batch_picker import BatchPicker
        from station.workflow.runner import BatchRunner

        batches = BatchRunner.find_batches(self.app.runs_dir)
        if not batches:
            self.notify("No batch in the runs folder yet.")
            return

        def chosen(path) -> None:
            if path is None:
                return
            from station.errors import StationError

            try:
                view = BatchRunner.view(path)
            except StationError as exc:
                self.app.show_error(exc)
                return
            running = self.app.runner
            if running is not None and running.batch_dir.resolve() != view.batch_dir.resolve():
                self.notify("A batch is running: Compare shows it until it is finished.",
                            severity="warning")
                return
            self._batch, self._index = view, 0
            self.action_reload()

        self.app.push_screen(BatchPicker("Compare which batch?", batches), chosen)

    def action_profile(self, delta: int) -> None:
        batch = self.batch
        if batch:
            self._index = (self._index + delta) % len(batch.plan.profiles)
            self.action_reload()

    def action_reload(self) -> None:
        batch = self.batch
        title = self.query_one("#cmp-title", Static)
        if batch is None:
            title.update("No batch yet: measure one on the Batch screen (2).")
            return
        spec = batch.plan.profiles[self._index % len(batch.plan.profiles)]
        title.update(f"{batch.plan.name} · profile {spec.title}: computing…")
        self.compute(batch, spec.label)

    @work(thread=True, exclusive=True, exit_on_error=False, group="compare")
    def compute(self, batch, label: str) -> None:
        from station.errors import StationError
        from station.workflow.analysis import compare_profile

        try:
            summary = compare_profile(batch, label)
        except StationError as exc:
            self.app.call_from_thread(self._empty, batch, label, str(exc))
            return
        self.app.call_from_thread(self._show, batch, summary)

    def _empty(self, batch, label: str, why: str) -> None:
        self.query_one("#cmp-title", Static).update(f"{batch.plan.name} · profile {label}: {why}")
        self.query_one("#cmp-key", Static).update("")
        self.query_one("#cmp-table", DataTable).clear(columns=True)
        self.query_one("#cmp-flags", Static).update("")
        self.query_one("#cmp-plot", FDPlot).show([])

    def _show(self, batch, summary) -> None:
        self.query_one("#cmp-title", Static).update(
            f"{markup(batch.plan.name)} · profile {markup(summary.name)}: {summary.n_cuts} cuts vs estimate"
        )
        table = self.query_one("#cmp-table", DataTable)
        table.clear(columns=True)
        rows = []
        for stat in summary.stats:
            if all(v is None for v in stat.values):
                continue
            unit = f" ({stat.unit})" if stat.unit else ""
            decimals = row_decimals([*stat.values, stat.mean])
            rows.append((
                f"{stat.label}{unit}", *(_fmt(v, decimals) for v in stat.values),
                _fmt(stat.mean, decimals),
                "–" if stat.cv is None else f"{100 * stat.cv:.0f} %",
            ))
        # the metric names whole, with their units (never cut to a fixed width)
        table.add_column("Metric", width=max([len(r[0]) for r in rows] + [6]))
        table.add_columns(*(cell(c.label) for c in summary.cuts), "mean", "CV (%)")
        for row in rows:
            table.add_row(*row)
        flags = list(summary.flags) + [d.message for d in summary.deviations]
        self.query_one("#cmp-flags", Static).update(
            "\n".join(f"⚑ {f}" for f in flags) if flags else "No flags: the cuts agree."
        )
        # the estimate first (under the cuts); the key line above names every curve (plotext's
        # legend box would hide the start of the stroke)
        series = estimate_series(summary.estimate) if summary.estimate is not None else []
        key = []
        for i, cut in enumerate(summary.cuts):
            color = CUT_COLORS[i % len(CUT_COLORS)]
            series.append(
                Series(np.asarray(cut.press.d_mm), np.asarray(cut.press.force_n), "", color)
            )
            key.append(f"[{color}]━ {markup(cut.label)}[/]")
        if summary.estimate is not None:
            key.append(f"[{ESTIMATE_COLORS[0]}]•••[/] [{ESTIMATE_COLORS[1]}]•••[/] estimate")
        self.query_one("#cmp-key", Static).update(
            "  ".join(key) + "   (press, N vs mm; p plot/table)"
        )
        self.query_one("#cmp-plot", FDPlot).show(series)
