"""Springs: characterize a spring variant from three samples (fit and correction factor)."""

from __future__ import annotations

import threading

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import DataTable, Static

from station.ui.dialogs.message import TextDialog
from station.ui.screens.base import StationScreen
from station.ui.widgets.fdplot import FDPlot
from station.ui.widgets.traces import trace_series
from station.ui.text import cell
from station.workflow.springs import SAMPLES_PER_VARIANT, SpringVariant


class SpringsScreen(StationScreen):
    MODE = "springs"
    CSS_PATH = "springs.tcss"
    BINDINGS = [
        Binding("k", "family", "Side/base"),
        Binding("v", "variant", "Size"),
        Binding("r", "record", "Record sample"),
        Binding("x", "stop", "Stop rec"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.variant = SpringVariant()
        self.fits: list = []
        self._stop = threading.Event()
        self._busy = False

    def compose_body(self) -> ComposeResult:
        yield Static("", id="spring-title", classes="prompt")
        with Horizontal(id="spring-body"):
            with Vertical(id="spring-left"):
                yield DataTable(id="spring-table", zebra_stripes=True)
                yield Static("", id="spring-summary")
            yield FDPlot(id="spring-plot")

    def on_mount(self) -> None:
        table = self.query_one("#spring-table", DataTable)
        table.add_columns("Sample", "k (N/mm)", "R²", "factor")
        self.set_interval(0.25, self._poll)
        self.refresh_view()

    def refresh_view(self) -> None:
        n = len(self.fits)
        if n < SAMPLES_PER_VARIANT:
            todo = f"Mount sample {n + 1} of {SAMPLES_PER_VARIANT} on the spring rig and press r."
        else:
            todo = "All samples measured; v starts another size, k the other family."
        self.query_one("#spring-title", Static).update(f"{self.variant.label}: {todo}")
        table = self.query_one("#spring-table", DataTable)
        table.clear()
        for fit in self.fits:
            factor = "–" if fit.factor is None else f"{fit.factor:.3f}"
            table.add_row(cell(fit.label), f"{fit.k_n_per_mm:.3f}", f"{fit.r2:.4f}", factor)
        summary = self.query_one("#spring-summary", Static)
        try:
            fea = self.variant.fea_slope_n_per_mm()
            fea_text = f"FEA slope {fea:.3f} N/mm"
        except Exception as exc:  # noqa: BLE001 - a size outside the tables is shown, not raised
            fea_text = str(exc)
        if not self.fits:
            summary.update(fea_text)
            return
        from station.workflow.springs import summarize

        s = summarize(self.variant, self.fits)
        text = f"{fea_text}\nk = {s.k_mean_n_per_mm:.3f} ± {s.k_sd_n_per_mm:.3f} N/mm"
        if s.factor_mean is not None:
            paper = {"side": "0.57 ± 0.022", "base": "0.49 ± 0.005"}[self.variant.kind]
            text += f"\nfactor = {s.factor_mean:.3f} ± {s.factor_sd:.3f} (paper {paper})"
        summary.update(text)

    def _poll(self) -> None:
        if self._busy:
            self.query_one("#spring-plot", FDPlot).show(trace_series(self.bench.trace()))

    def action_family(self) -> None:
        if self._busy:
            return
        kind = "base" if self.variant.kind == "side" else "side"
        self.variant = SpringVariant(kind) if kind == "side" else SpringVariant("base", 1.4, 20.0)
        self.fits = []
        self.refresh_view()

    def action_variant(self) -> None:
        if self._busy:
            return
        example = "1.2" if self.variant.kind == "side" else "20 x 1.4"

        def chosen(text: str | None) -> None:
            if not text:
                return
            try:
                self.variant = SpringVariant.parse(self.variant.kind, text)
            except Exception as exc:  # noqa: BLE001
                self.app.show_error(exc)
                return
            self.fits = []
            self.refresh_view()

        prompt = "Thickness T in mm:" if self.variant.kind == "side" else "Width x thickness in mm:"
        self.app.push_screen(TextDialog("Spring size", prompt, example), chosen)

    def action_record(self) -> None:
        if self._busy:
            return
        if len(self.fits) >= SAMPLES_PER_VARIANT:
            self.fits = []
        self._busy = True
        self._stop.clear()
        self.refresh_bindings()
        self.measure(self.variant, len(self.fits) + 1)

    def action_stop(self) -> None:
        self._stop.set()

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        if action == "stop":
            return self._busy
        if action in ("family", "variant", "record"):
            return not self._busy
        return True

    @work(thread=True, exclusive=True, exit_on_error=False, group="spring")
    def measure(self, variant: SpringVariant, sample: int) -> None:
        from station.workflow.springs import fit_run

        try:
            self.bench.mount_spring(variant, sample)
            self.bench.tare()
            result = self.bench.record_run(
                batch=variant.batch, sample=f"S{sample}", cut=sample, stop=self._stop,
                rig=variant.rig, spring=variant.to_dict(),
            )
            fit = fit_run(result.path, variant, label=f"S{sample}")
        finally:
            self._busy = False
        self.app.call_from_thread(self._fitted, fit)

    def _fitted(self, fit) -> None:
        self.fits.append(fit)
        self.refresh_view()

    def on_worker_state_changed(self, event) -> None:
        super().on_worker_state_changed(event)
        if event.worker.group == "spring" and event.worker.is_finished:
            self.refresh_bindings()
