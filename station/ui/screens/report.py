"""Report: generate the batch report and show where it is."""

from __future__ import annotations

from pathlib import Path

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import Static

from station.ui.screens.base import StationScreen


class ReportScreen(StationScreen):
    MODE = "report"
    BINDINGS = [Binding("g", "generate", "Generate report"), Binding("enter", "generate", "Generate", show=False)]
    DEFAULT_CSS = """
    ReportScreen #report-text { padding: 1 2; height: 1fr; }
    """

    def compose_body(self) -> ComposeResult:
        yield Static("", id="report-text")

    def on_mount(self) -> None:
        self.refresh_text()
        self._generate_if_wanted()

    def on_screen_resume(self) -> None:
        super().on_screen_resume()
        if self.is_mounted:
            self.refresh_text()
            self._generate_if_wanted()

    def _generate_if_wanted(self) -> None:
        """The Batch screen's Enter at the end of a batch asks for the report."""
        if self.app.report_wanted:
            self.app.report_wanted = False
            self.action_generate()

    def _batch_dir(self) -> Path | None:
        runner = self.app.runner
        return runner.batch_dir if runner is not None else None

    def refresh_text(self, extra: str = "") -> None:
        batch_dir = self._batch_dir()
        lines = []
        if batch_dir is None:
            lines.append("No batch yet: run or resume one on the Batch screen (2).")
        else:
            done, total = self.app.runner.progress
            lines.append(f"Batch [b]{self.app.runner.plan.name}[/b]: {done} of {total} cuts measured.")
            lines.append(f"Runs in {batch_dir}")
            lines.append("")
            lines.append("Press g to write the report (HTML with figures, CSV tables beside it).")
        if self.app.last_report is not None:
            lines += ["", f"[b]Report:[/b] {self.app.last_report}",
                      "Open it in a browser; it needs no network."]
        if extra:
            lines += ["", extra]
        self.query_one("#report-text", Static).update("\n".join(lines))

    def action_generate(self) -> None:
        batch_dir = self._batch_dir()
        if batch_dir is None:
            self.notify("Start or resume a batch first (screen 2).", severity="warning")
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
        self.app.call_from_thread(self.notify, f"Report written: {path}", title="Report")
