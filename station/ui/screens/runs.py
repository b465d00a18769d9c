"""Runs: browse and filter the run files, open one (plot, metadata, notes, status)."""

from __future__ import annotations

import json
from pathlib import Path

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import DataTable, Input, Static

from station.errors import StationError
from station.ui.dialogs.message import TextDialog
from station.ui.screens.base import StationScreen
from station.ui.widgets.fdplot import FDPlot, Series
from station.ui.text import cell, markup
from station.ui.widgets.paths import short_path
from station.ui.widgets.traces import MEASURED_KEY, PRESS_COLOR, RELEASE_COLOR


class RunsScreen(StationScreen):
    MODE = "runs"
    CSS_PATH = "runs.tcss"
    BINDINGS = [
        Binding("slash", "filter", "Filter"),
        Binding("n", "note", "Note"),
        Binding("g", "toggle_flag", "Flag on/off"),
        Binding("f5", "reload", "Reload"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._infos: list = []
        self._open: Path | None = None
        self._decisions: dict = {}

    def compose_body(self) -> ComposeResult:
        yield Input(placeholder="filter: batch, sample, status…  (/ to type, Enter to open)", id="filter")
        with Horizontal(id="runs-body"):
            yield DataTable(id="runs", cursor_type="row", zebra_stripes=True)
            with Vertical(id="run-detail"):
                yield Static(MEASURED_KEY, classes="hint")
                yield FDPlot(id="run-plot")
                with VerticalScroll(id="run-meta-box"):
                    yield Static("Select a run and press Enter.", id="run-meta")

    def on_mount(self) -> None:
        table = self.query_one("#runs", DataTable)
        # the columns that tell runs apart first: they stay visible at 80 columns
        table.add_columns("Profile", "Cut", "Status", "Batch", "Samples")
        table.focus()
        self.action_reload()

    def on_screen_suspend(self) -> None:
        self._left = True

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        # Coming back: list again (runs may have been recorded meanwhile). The first resumes
        # follow the mount, which has just listed.
        if self.is_mounted and getattr(self, "_left", False):
            self._left = False
            self.action_reload()

    @work(thread=True, exclusive=True, exit_on_error=False, group="runs")
    def action_reload(self) -> None:
        from station.storage.listing import list_runs

        from station.workflow.runner import BatchRunner

        runs_dir = self.app.runs_dir
        infos = list_runs(runs_dir) if runs_dir.exists() else []
        decisions = BatchRunner.decisions(runs_dir) if runs_dir.exists() else {}
        self.app.call_from_thread(self._fill, infos, decisions)

    def _fill(self, infos, decisions=None) -> None:
        self._infos = list(infos)
        if decisions is not None:
            self._decisions = decisions
        words = self.query_one("#filter", Input).value.lower().split()
        self._filled_words = words
        table = self.query_one("#runs", DataTable)
        table.clear()
        for info in self._infos:
            status = run_status_text(info, self._decisions.get(info.path.resolve()))
            text = f"{info.batch} {info.sample} {status} {info.path.name}".lower()
            if all(w in text for w in words):
                table.add_row(cell(info.sample), str(info.cut or ""), cell(status), cell(info.batch),
                              str(info.n_samples), key=str(info.path))
        if not table.row_count:
            self.query_one("#run-meta", Static).update(
                "No runs here yet." if not self._infos else "No run matches the filter."
            )

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.value.lower().split() != getattr(self, "_filled_words", None):
            self._fill(self._infos)

    def on_input_submitted(self) -> None:
        self.query_one("#runs", DataTable).focus()

    def on_key(self, event) -> None:
        if event.key == "escape" and self.focused is self.query_one("#filter", Input):
            self.query_one("#runs", DataTable).focus()
            event.stop()

    def action_filter(self) -> None:
        self.query_one("#filter", Input).focus()

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        self.open_run(Path(event.row_key.value))

    @work(thread=True, exclusive=True, exit_on_error=False, group="open")
    def open_run(self, path: Path) -> None:
        from station.storage.reader import load_run

        try:
            run = load_run(path)
        except StationError as exc:  # a damaged file: said where the run would be shown
            self.app.call_from_thread(self._show_unreadable, path, exc)
            return
        self.app.call_from_thread(self._show, run)

    def _show_unreadable(self, path: Path, exc: StationError) -> None:
        self._open = None
        self.query_one("#run-plot", FDPlot).show([], title=path.name)
        self.query_one("#run-meta", Static).update(
            f"[b]{markup(path.name)}[/b] cannot be shown: {markup(exc)}"
        )

    def _show(self, run) -> None:
        self._open = run.path
        data = run.data
        d, f, direction = data["disp_mm"].to_numpy(), data["force_n"].to_numpy(), data["direction"].to_numpy()
        self.query_one("#run-plot", FDPlot).show(
            [
                Series(d, _mask(f, direction >= 0), "", PRESS_COLOR),
                Series(d, _mask(f, direction < 0), "", RELEASE_COLOR),
            ],
            title=run.path.name,
        )
        meta = run.meta
        keys = ("sample", "cut", "batch", "operator", "status", "status_reason", "start_time",
                "end_time", "note", "flagged")
        lines = [f"[b]{k}[/b]: {markup(meta.get(k, ''))}" for k in keys if meta.get(k, "") not in ("", None)]
        wire = {k: v for k, v in meta.items() if k in ("frames", "corrupt", "missing", "gaps", "resets")}
        if wire:
            lines.append("[b]wire[/b]: " + json.dumps(wire))
        rec = self._decisions.get(run.path.resolve())
        if rec is not None and rec.override is not None:
            o = rec.override
            lines.append(f"[b]batch[/b]: kept by override ({o.run_status} run): {markup(o.reason)} "
                         f"— {markup(o.by)}, {o.at}")
        elif rec is not None:
            lines.append(f"[b]batch[/b]: {rec.status.value}")
        lines.append(f"[b]samples[/b]: {len(data)}")
        lines.append(f"[b]file[/b]: {markup(short_path(run.path, 36))}")
        self.query_one("#run-meta", Static).update("\n".join(lines))

    def action_note(self) -> None:
        if self._open is None:
            self.notify("Open a run first (Enter on a row).")
            return
        path = self._open

        def chosen(note: str | None) -> None:
            if note is not None:
                self._set_note(path, note, None)

        self.app.push_screen(TextDialog("Note", f"Note for {path.name}:"), chosen)

    def action_toggle_flag(self) -> None:
        if self._open is None:
            return
        info = next((i for i in self._infos if i.path == self._open), None)
        self._set_note(self._open, info.note if info else "", not (info and info.flagged))

    @work(thread=True, exclusive=True, exit_on_error=False, group="note")
    def _set_note(self, path: Path, note: str, flagged: bool | None) -> None:
        from station.storage.reader import set_run_note

        set_run_note(path, note, flagged)
        self.app.call_from_thread(self.notify, f"Saved in {path.name}.")
        self.app.call_from_thread(self.action_reload)
        self.app.call_from_thread(self.open_run, path)


def run_status_text(info, rec=None) -> str:
    """The run's status as stored, and what its batch decided: "aborted ✓ override"."""
    text = info.status
    if rec is not None and rec.finished:
        text += " ⚑" if rec.status.value == "flagged" else " ✓"
        if rec.override is not None:
            text += " override"
    elif info.flagged:
        text += " ⚑"
    if info.path.parent.name == "retaken":
        text += " retaken"
    return text


def _mask(values, keep):
    import numpy as np

    return np.where(keep, np.asarray(values, float), np.nan)
