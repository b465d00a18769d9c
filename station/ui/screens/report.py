"""Report: choose a batch folder, write its report, and show where it is."""

from __future__ import annotations

from pathlib import Path

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import OptionList, Static
from textual.widgets.option_list import Option

from station.ui.widgets.paths import short_path
from station.ui.screens.base import StationScreen


def batch_folders(runs_dir: Path) -> list[Path]:
    """Folders under ``runs_dir`` holding run files, newest first."""
    if not runs_dir.is_dir():
        return []
    found = [p for p in runs_dir.iterdir() if p.is_dir() and any(p.glob("*.h5"))]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


class ReportScreen(StationScreen):
    MODE = "report"
    BINDINGS = [
        Binding("g", "generate", "Write report"),
        Binding("f5", "reload", "Rescan"),
    ]
    DEFAULT_CSS = """
    ReportScreen #report-body { height: 1fr; }
    ReportScreen #batches { width: 34; height: 1fr; }
    ReportScreen #report-text { padding: 0 2; width: 1fr; }
    """

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="report-body"):
            yield OptionList(id="batches")
            yield Static("", id="report-text")

    def on_mount(self) -> None:
        self.action_reload()
        self._generate_if_wanted()

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        if self.is_mounted:
            self.action_reload()
            self._generate_if_wanted()

    def _generate_if_wanted(self) -> None:
        """The Batch screen's Enter at the end of a batch asks for the report."""
        if self.app.report_wanted:
            self.app.report_wanted = False
            self.action_generate()

    def action_reload(self) -> None:
        options = self.query_one("#batches", OptionList)
        folders = batch_folders(self.app.runs_dir)
        current = self.app.runner.batch_dir if self.app.runner is not None else None
        if current is not None and current in folders:
            folders.remove(current)
            folders.insert(0, current)
        options.clear_options()
        for folder in folders:
            n = len(list(folder.glob("*.h5")))
            options.add_option(Option(f"{folder.name}\n[dim]{n} runs[/dim]", id=str(folder)))
        if folders:
            options.highlighted = 0
        options.focus()
        self.refresh_text()

    def _selected(self) -> Path | None:
        options = self.query_one("#batches", OptionList)
        if options.highlighted is None or not options.option_count:
            return None
        return Path(options.get_option_at_index(options.highlighted).id)

    def on_option_list_option_highlighted(self) -> None:
        self.refresh_text()

    def on_option_list_option_selected(self) -> None:
        self.action_generate()

    def refresh_text(self, extra: str = "") -> None:
        batch_dir = self._selected()
        lines = []
        if batch_dir is None:
            lines.append("No runs yet: measure a batch (screen 2) or springs (screen 5) first.")
        else:
            runner = self.app.runner
            lines.append(f"Batch [b]{batch_dir.name}[/b]")
            if runner is not None and runner.batch_dir == batch_dir:
                done, total = runner.progress
                lines.append(f"{done} of {total} cuts measured.")
            lines += ["Runs in", f"  {short_path(batch_dir, 40)}", "",
                      "Enter or g writes its report: HTML with the figures, CSV tables beside it."]
        if self.app.last_report is not None:
            lines += ["", "[b]Report:[/b]", f"  {short_path(self.app.last_report, 40)}",
                      "Open it in a browser; it needs no network."]
        if extra:
            lines += ["", extra]
        self.query_one("#report-text", Static).update("\n".join(lines))

    def action_generate(self) -> None:
        batch_dir = self._selected()
        if batch_dir is None:
            self.notify("There is no batch with runs to report on yet.", severity="warning")
            return
        self.refresh_text("Writing the report…")
        self.generate(batch_dir)

    @work(thread=True, exclusive=True, exit_on_error=False, group="report")
    def generate(self, batch_dir: Path) -> None:
        from station.workflow.analysis import generate_report

        try:
            path = generate_report(batch_dir)
        finally:
            self.app.call_from_thread(self.refresh_text)
        self.app.last_report = path
        self.app.call_from_thread(self.refresh_text)
        self.app.call_from_thread(self.notify, f"Report written: {short_path(path, 60)}", title="Report")
