"""Choose a batch folder: for resuming an interrupted batch, or for Compare."""

from __future__ import annotations

from pathlib import Path

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Label, OptionList, Static
from textual.widgets.option_list import Option

from station.ui.dialogs.message import dialog_css
from station.workflow.runner import BatchInfo


def batch_line(info: BatchInfo) -> str:
    """One batch in a line: name, cuts done, overrides, when it last changed."""
    state = "finished" if info.finished else f"{info.done} of {info.total} cuts"
    overrides = f", {info.overrides} by override" if info.overrides else ""
    return f"{info.name}  ·  {state}{overrides}  ·  {info.changed[:16].replace('T', ' ')} UTC"


class BatchPicker(ModalScreen[Path | None]):
    """A list of batches, newest first; Enter picks one, Esc cancels (None)."""

    DEFAULT_CSS = dialog_css("BatchPicker") + """
    BatchPicker OptionList { height: auto; max-height: 12; }
    """
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, batches: list[BatchInfo], hint: str = "") -> None:
        super().__init__()
        self._title, self._batches, self._hint = title, list(batches), hint

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(self._title, classes="title")
            yield OptionList(
                *(Option(batch_line(b), id=str(i)) for i, b in enumerate(self._batches)),
                id="batches",
            )
            yield Static(self._hint or "↑↓ choose · Enter opens · Esc cancels", classes="hint")

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(self._batches[int(event.option.id)].path)

    def action_cancel(self) -> None:
        self.dismiss(None)
