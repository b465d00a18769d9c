"""The batch's cuts as a table: cut, profile, status (the current cut highlighted)."""

from __future__ import annotations

from textual.widgets import DataTable

from station.ui.text import cell
from station.workflow.runner import Phase, StepStatus

STATUS_MARK = {
    StepStatus.PENDING: "·",
    StepStatus.RECORDED: "review",
    StepStatus.ACCEPTED: "✓ ok",
    StepStatus.FLAGGED: "⚑ flag",
}


class StepTable(DataTable):
    """Read-only: it follows the batch; Enter belongs to the screen's next step."""

    DEFAULT_CSS = """
    StepTable { height: 1fr; }
    """

    def __init__(self, **kwargs) -> None:
        super().__init__(cursor_type="row", zebra_stripes=True, **kwargs)
        self.can_focus = False

    def on_mount(self) -> None:
        self.add_columns("Cut", "Profile", "Status")

    def show(self, plan, runner, *, recording: bool = False) -> None:
        self.clear()
        if plan is None:
            return
        for step in plan.steps():
            spec = plan.profiles[step.index]
            status = STATUS_MARK[runner.record(step).status] if runner else "·"
            if runner and runner.step == step and (recording or runner.phase is Phase.RECORD):
                status = "● rec"
            self.add_row(f"{step.label}{step.cut}", cell(spec.name[:12]), status, key=step.key)
        if runner is not None and runner.step is not None:
            self.move_cursor(row=self.get_row_index(runner.step.key))
