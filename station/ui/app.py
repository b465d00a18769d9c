"""The Textual bench app: a thin layer over the UI-free core.

The App owns the bench (the rig connection, and in demo mode the virtual rig): it opens it on
mount and closes it on unmount. Screens call the core only from thread workers and show every
:class:`~station.errors.StationError` as a dialog or notification in the technician's words.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Iterable

from textual import work
from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.reactive import reactive
from textual.worker import Worker, WorkerState

from station.errors import StationError
from station.ui.dialogs.help import HelpScreen
from station.ui.dialogs.message import ConfirmDialog, ErrorDialog
from station.ui.screens.batch import BatchScreen
from station.ui.screens.compare import CompareScreen
from station.ui.screens.live import LiveScreen
from station.ui.screens.report import ReportScreen
from station.ui.screens.rig import RigScreen
from station.ui.screens.runs import RunsScreen
from station.ui.screens.springs import SpringsScreen
from station.ui.widgets.navbar import SCREEN_HELP, SCREENS
from station.workflow.bench import Bench
from station.workflow.plan import BatchPlan


class StationApp(App[None]):
    """The station. ``bench`` is created by the caller and opened when the app mounts."""

    rig_text: reactive[str] = reactive("Rig: not connected")
    """The status line under the navigation bar (every screen's RigStatus watches it)."""
    rig_state: reactive[str] = reactive("")
    """"connected", "lost" or "" (connecting / never connected); screens may watch it."""

    TITLE = "Shape-Haptics Station"
    CSS_PATH = "app.tcss"
    MODES = {
        "rig": RigScreen,
        "batch": BatchScreen,
        "live": LiveScreen,
        "runs": RunsScreen,
        "springs": SpringsScreen,
        "compare": CompareScreen,
        "report": ReportScreen,
    }
    BINDINGS = [
        *(
            Binding(key, f"switch_mode('{mode}')", label, show=False)
            for mode, key, label in SCREENS
        ),
        Binding("question_mark,f1", "help", "Help"),
        Binding("q", "quit", "Quit"),
    ]

    def __init__(
        self,
        bench: Bench,
        *,
        plan: BatchPlan | None = None,
        start: str = "rig",
        connect: bool = True,
    ) -> None:
        super().__init__()
        self.bench = bench
        self.plan = plan
        """The batch plan shown on the Batch screen (the demo batch in demo mode)."""
        self.runner = None
        """The running :class:`~station.workflow.runner.BatchRunner`, once a batch starts."""
        self.last_report: Path | None = None
        self.report_wanted = False
        """Set by the Batch screen when the technician asks for the report at the end."""
        self._start = start
        self._connect = connect

    @property
    def runs_dir(self) -> Path:
        return self.bench.runs_dir

    def on_mount(self) -> None:
        self.switch_mode(self._start)
        if self._connect:
            self.open_rig(None)
        self.set_interval(0.5, self._watch_rig)

    def _watch_rig(self) -> None:
        """Say so on every screen when the rig stops answering (cable pulled, reset)."""
        lost = self.bench.lost_reason
        if lost and self.rig_state == "connected":
            self.set_rig_text("Rig: connection lost · reconnect it on the Rig screen (1)", "lost")
            self.notify(
                f"{lost}. Everything recorded so far is stored. Plug the rig back in, then "
                "press Enter on its port on the Rig screen (1).",
                title="Rig disconnected", severity="error", timeout=15,
            )

    def on_unmount(self) -> None:
        self.bench.close()

    # -- the rig ------------------------------------------------------------------------------
    @work(thread=True, exclusive=True, exit_on_error=False, group="rig")
    def open_rig(self, port: str | None) -> None:
        """Open the bench (start the virtual rig in demo mode) and connect to ``port``."""
        self.call_from_thread(self.set_rig_text, "Rig: connecting…", "")
        try:
            identity = self.bench.connect(port)
        except StationError:
            self.call_from_thread(self.set_rig_text, "Rig: not connected", "lost")
            self.call_from_thread(self.switch_mode, "rig")
            raise
        self.call_from_thread(self.rig_connected, identity)

    def rig_connected(self, identity: str) -> None:
        self.set_rig_text(f"Rig: {self.bench.port_label} · {identity}", "connected")
        self.notify(f"Connected: {identity}", title="Rig")

    def set_rig_text(self, text: str, state: str) -> None:
        """Update the status line every screen shows (``state``: connected, lost or "")."""
        self.rig_text = text
        self.rig_state = state

    # -- errors -------------------------------------------------------------------------------
    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.state is WorkerState.ERROR:
            self.show_error(event.worker.error)

    def show_error(self, error: BaseException | None) -> None:
        """Every error the technician sees goes through here: words, never a traceback."""
        if isinstance(error, StationError):
            if len(error.message) > 110:
                self.push_screen(ErrorDialog(error.title, error.message))
            else:
                self.notify(error.message, title=error.title, severity="error", timeout=8)
        else:
            self.push_screen(
                ErrorDialog(
                    "Unexpected problem",
                    f"{type(error).__name__}: {error}\n\nThe data already recorded is kept. "
                    "If this repeats, run with STATION_DEBUG=1 and report it.",
                )
            )

    async def action_quit(self) -> None:
        """Quitting during a recording asks first (the run would be stored "aborted")."""
        if not self.bench.recording:
            self.exit()
            return
        if isinstance(self.screen, ConfirmDialog):
            return  # already asking

        def answered(yes: bool | None) -> None:
            if yes:
                self.exit()

        self.push_screen(
            ConfirmDialog(
                "Quit during a recording?",
                "A cut is being recorded. Quitting stops it: the samples so far are kept in a "
                "run marked 'aborted', which does not count as a good cut (on resume you retake "
                "it, or keep it with a reason).",
                yes="Quit", no="Keep recording",
            ),
            answered,
        )

    def action_help(self) -> None:
        self.push_screen(HelpScreen())

    # -- command palette ------------------------------------------------------------------------
    def get_system_commands(self, screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        for mode, key, label in SCREENS:
            yield SystemCommand(
                f"Go to {label} ({key})", SCREEN_HELP[mode], partial(self.switch_mode, mode)
            )
        yield SystemCommand("Tare", "Zero the force now (nothing may touch the sensor)",
                            self._palette_tare)
        yield SystemCommand("Connect the rig", "Find the rig on USB (or start the virtual rig) and connect",
                            partial(self.open_rig, None))
        yield SystemCommand("Write the report", "Write the batch report (Report screen)",
                            self._palette_report)
        yield SystemCommand("Help", "The keys and the batch workflow", self.action_help)

    def _palette_tare(self) -> None:
        self.switch_mode("rig")
        self.call_after_refresh(lambda: self.screen.action_tare())

    def _palette_report(self) -> None:
        self.report_wanted = True
        self.switch_mode("report")
