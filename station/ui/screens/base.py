"""What every station screen shares: the navigation bar, the rig status line, the footer."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.screen import Screen
from textual.widgets import Footer
from textual.worker import Worker, WorkerState

from station.ui.widgets.navbar import NavBar
from station.ui.widgets.status import RigStatus


class StationScreen(Screen):
    """Subclasses set ``MODE`` and implement ``compose_body()``."""

    MODE = ""

    def compose(self) -> ComposeResult:
        yield NavBar(self.MODE)
        yield RigStatus()
        yield from self.compose_body()
        yield Footer()

    def compose_body(self) -> ComposeResult:
        yield from ()

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        """A screen's worker that failed is shown like the app's own: Worker.StateChanged
        does not bubble, so without this a refused tare on the Batch screen went unseen."""
        if event.state is WorkerState.ERROR:
            self.app.show_error(event.worker.error)

    def on_screen_resume(self) -> None:
        """Screens override this to refresh when shown again (call super)."""

    @property
    def bench(self):
        return self.app.bench
