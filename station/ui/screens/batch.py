"""Batch: the plan, then cut by cut: mount -> tare -> record -> review -> next.

Enter always does the obvious next step, and the prompt line says what it is. The state
machine is :class:`station.workflow.runner.BatchRunner`; this screen only shows it and runs
the bench's blocking calls in workers.
"""

from __future__ import annotations

import threading

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import ProgressBar, Static

from station.errors import StationError
from station.ui.dialogs.message import TextDialog
from station.ui.screens.base import StationScreen
from station.ui.screens.batch_plan import PlanActions
from station.ui.widgets.fdplot import FDPlot
from station.ui.widgets.steps import StepTable
from station.ui.widgets.traces import PLOT_KEY, fmt_reading, trace_series
from station.workflow.runner import BatchRunner, Phase, times_text

class BatchScreen(PlanActions, StationScreen):
    MODE = "batch"
    CSS_PATH = "batch.tcss"
    # Enter does the obvious next step; the footer names it (one Enter binding per phase,
    # check_action enables the one that applies).
    BINDINGS = [
        Binding("enter", "next('start')", "Start: tare+record", priority=True),
        Binding("enter", "next('measure')", "Tare+record", priority=True),
        Binding("enter", "next('recording')", "Recording…", priority=True),
        Binding("enter", "next('accept')", "Accept", priority=True),
        Binding("enter", "next('retake')", "Retake", priority=True),
        Binding("enter", "next('report')", "Write report", priority=True),
        Binding("r", "retake", "Retake"),
        Binding("a", "accept_anyway", "Accept anyway"),
        Binding("f", "flag", "Flag+note"),
        Binding("x", "stop", "Stop"),
        Binding("l", "load", "Load"),
        Binding("s", "save", "Save"),
        Binding("e", "edit", "Cuts×cycles"),
        Binding("a", "add", "Add profile", show=False),
        Binding("d", "drop", "Drop last", show=False),
        Binding("o", "only", "Only the first profile", show=False),
        Binding("u", "resume", "Resume"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self._stop = threading.Event()
        self._busy = False
        self._warned = False
        self._estimate = None

    def compose_body(self) -> ComposeResult:
        with Horizontal(id="batch-body"):
            with Vertical(id="steps-pane"):
                yield Static("", id="plan-title", classes="panel-title")
                yield StepTable(id="steps")
            with Vertical(id="run-pane"):
                yield Static("", id="prompt", classes="prompt")
                yield ProgressBar(id="progress", show_eta=False)
                yield Static("", id="detail", classes="hint")
                yield Static(PLOT_KEY, classes="plot-key")
                yield FDPlot(id="plot")

    def on_mount(self) -> None:
        self.watch(self.app, "rig_state", lambda _: self.rig_changed(), init=False)
        self.refresh_view()
        self.set_interval(0.25, self._poll_trace)

    # -- view ---------------------------------------------------------------------------------
    @property
    def runner(self) -> BatchRunner | None:
        return self.app.runner

    def refresh_view(self) -> None:
        self.refresh_bindings()
        plan = self.app.plan
        title = self.query_one("#plan-title", Static)
        prompt = self.query_one("#prompt", Static)
        progress = self.query_one("#progress", ProgressBar)
        runner = self.runner
        self.query_one("#steps", StepTable).show(plan, runner, recording=self._busy)
        if plan is None:
            title.update("No batch plan")
            prompt.update("Press l to load a batch plan (TOML).")
            progress.update(total=1, progress=0)
            return
        title.update(
            f"{plan.name}\n{len(plan.profiles)} profile{'s' if len(plan.profiles) > 1 else ''}"
            f" × {plan.cuts} cuts, {plan.cycles} cycles each"
        )
        if runner is None:
            first = plan.steps()[0]
            resumable = (self.app.runs_dir / plan.name / "batch-state.json").exists()
            if resumable:
                prompt.update(f"Batch {plan.name} was started before: press Enter to resume it.")
            else:
                spec = plan.profiles[first.index]
                text = (
                    f"Mount profile {spec.label} ({spec.name}), cut 1 of {plan.cuts}, "
                    "leave it at rest, then press Enter."
                )
                others = self._resumable()
                if others:
                    text += f"\n(Batch {others[0].name} was interrupted: u resumes it.)"
                elif len(plan.profiles) > 1:
                    text += f"\n(o keeps profile {spec.label} alone; e sets cuts × cycles.)"
                prompt.update(text)
            progress.update(total=len(plan.steps()), progress=0)
            return
        done, total = runner.progress
        progress.update(total=total, progress=done)
        text = runner.prompt()
        if runner.phase is Phase.DONE:
            text += " Press Enter to write the report."
        prompt.update(text)

    def _poll_trace(self) -> None:
        """Repaint the live curve; the acquisition thread has stored every sample already."""
        if not self._busy:
            return
        trace = self.bench.trace()
        self._show_trace(trace)
        state, message = self.bench.recording_state()
        if state == "reconnecting":
            self.query_one("#detail", Static).update(
                f"[b red]Rig disconnected[/]: waiting for it to come back… ({message})"
            )
            if not self._warned:
                self._warned = True
                self.notify(
                    "The rig stopped answering. Everything recorded is stored; plug it back in "
                    "and the run continues.", title="Rig disconnected", severity="warning",
                )
        elif state == "running":
            self._warned = False

    def _show_trace(self, trace) -> None:
        plan = self.app.plan
        self.query_one("#plot", FDPlot).show(trace_series(trace, self._estimate))
        cycles = plan.cycles if plan else 0
        self.query_one("#detail", Static).update(
            f"{trace.state_label}   cycle {min(trace.cycles + 1, cycles)} of {cycles}   "
            f"{fmt_reading(trace.last_force_n, 'N')}  {fmt_reading(trace.last_disp_mm, 'mm')}  "
            f"{trace.samples} samples"
        )

    # -- actions ------------------------------------------------------------------------------
    def _enter_step(self) -> str:
        runner = self.runner
        if runner is None:
            return "start"
        if self._busy:
            return "recording"
        return {
            Phase.MOUNT: "measure", Phase.TARE: "measure", Phase.RECORD: "recording",
            Phase.REVIEW: "accept" if runner.review_problem() is None else "retake",
            Phase.DONE: "report",
        }[runner.phase]

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        runner = self.runner
        if action == "next":
            return parameters[0] == self._enter_step()
        if action in ("retake", "flag"):
            return runner is not None and runner.phase is Phase.REVIEW and not self._busy
        if action == "accept_anyway":
            return (
                runner is not None and runner.phase is Phase.REVIEW and not self._busy
                and runner.review_problem() is not None
            )
        if action == "stop":
            return self._busy
        if action in ("load", "edit", "add", "drop", "only"):
            return runner is None
        if action == "save":
            return not self._busy
        if action == "resume":
            return runner is None and bool(self._resumable())
        return True

    def action_next(self, _step: str = "") -> None:
        plan = self.app.plan
        if plan is None:
            self.action_load()
            return
        if self._busy:
            self.notify("Recording: press and release the slider; x stops early.")
            return
        if self.runner is None:
            try:
                self.app.runner = BatchRunner.open(plan, self.app.runs_dir)
            except StationError as exc:
                self.app.show_error(exc)
                return
            self.app.plan = self.app.runner.plan
            self._tell_set_aside()
            if self.app.runner.phase is not Phase.MOUNT or self.app.runner.progress[0]:
                self.refresh_view()  # resumed: show where it stands before doing anything
                self.show_review()
                return
        runner = self.runner
        if runner.phase in (Phase.MOUNT, Phase.TARE):
            self._busy = True
            self._stop.clear()
            self.refresh_bindings()
            self.measure_cut()
        elif runner.phase is Phase.REVIEW and runner.review_problem() is not None:
            self.action_retake()
        elif runner.phase is Phase.REVIEW:
            runner.accept()
            self._clear_review()
            self.refresh_view()
        elif runner.phase is Phase.DONE:
            self.app.report_wanted = True
            self.app.switch_mode("report")

    def action_retake(self) -> None:
        if self.runner and self.runner.phase is Phase.REVIEW and not self._busy:
            problem = self.runner.retake()
            self._clear_review()
            self.refresh_view()
            self.notify("The first recording is kept in retaken/; press Enter to record the cut again.")
            if problem:
                self.notify(problem, severity="warning")

    def action_flag(self) -> None:
        if not (self.runner and self.runner.phase is Phase.REVIEW):
            return

        def flagged(note: str | None) -> None:
            if note is not None and self.runner and self.runner.phase is Phase.REVIEW:
                problem = self.runner.flag(note)
                self._clear_review()
                self.refresh_view()
                if problem:
                    self.notify(problem, severity="warning")

        self.app.push_screen(
            TextDialog("Flag this cut", "Why? (kept with the run and in the report)",
                       placeholder="e.g. burr on the left edge"),
            flagged,
        )

    def action_accept_anyway(self) -> None:
        """Keep a cut whose run is not "ok": only with a reason, stored as an override."""
        runner = self.runner
        if not (runner and runner.phase is Phase.REVIEW and not self._busy):
            return
        problem = runner.review_problem()
        if problem is None:
            return
        step = runner.step

        def decided(reason: str | None) -> None:
            if reason is None or not (self.runner and self.runner.phase is Phase.REVIEW):
                return
            if not reason.strip():
                self.notify("Nothing changed: accepting a cut that is not good needs a reason.",
                            title="Not accepted", severity="warning")
                return
            self.runner.accept(override=reason)
            self.notify(f"Cut {step.label}{step.cut} accepted by override: {reason.strip()}",
                        title="Override recorded")
            self._clear_review()
            self.refresh_view()

        self.app.push_screen(
            TextDialog(
                "Accept a cut that is not good?",
                f"Cut {step.label}{step.cut}: {problem}.\nOnly good cuts count; r retakes it. "
                "To keep it anyway, say why (stored in the batch with your name and the time, "
                "and shown in the runs list and the report):",
                placeholder="e.g. the sample broke; this is all it gives",
            ),
            decided,
        )

    def _clear_review(self) -> None:
        """After a decision the next step starts clean: no plot or summary of the last cut."""
        self.query_one("#plot", FDPlot).show([])
        self.query_one("#detail", Static).update("")

    def action_stop(self) -> None:
        if self._busy:
            self._stop.set()

    # -- the cut ------------------------------------------------------------------------------
    @work(thread=True, exclusive=True, exit_on_error=False, group="cut")
    def measure_cut(self) -> None:
        """Mount (virtual rig), tare, record; every blocking call runs here, off the UI."""
        runner = self.runner
        step = runner.step
        spec = runner.plan.profiles[step.index]
        try:
            self.app.call_from_thread(self._say, f"Estimating the FD curve of {spec.title}…")
            self._estimate = self.bench.estimate(runner.plan, spec)
            # Mounting again on a retake is a no-op on a real rig; the virtual hand starts over.
            self.bench.mount(runner.plan, spec, step.cut)
            if runner.phase is Phase.MOUNT:
                runner.mounted()
            self.app.call_from_thread(self._say, f"Taring… leave {spec.label} at rest.")
            offset = self.bench.tare()
            runner.tared()
            self.app.call_from_thread(
                self._say,
                f"Tared ({offset:+.3f} N). Press and release {spec.label} "
                f"{times_text(runner.plan.cycles)}…",
                True,
            )
            result = self.bench.record(runner, step, self._stop)
            runner.recorded(result.path, status=result.status, reason=result.reason)
            summary = self._summary(result.path)
            self.app.call_from_thread(self._recorded, result, summary)
        except BaseException:
            if runner.phase is Phase.RECORD:
                runner.recording_failed()
            self.app.call_from_thread(self._idle)
            raise

    @work(thread=True, exclusive=True, exit_on_error=False, group="review")
    def show_review(self) -> None:
        """A batch resumed in review: show that cut's stored curve and summary."""
        runner = self.runner
        if runner is None or runner.phase is not Phase.REVIEW:
            return
        from station.storage.reader import load_run
        from station.workflow.readings import Trace

        step = runner.step
        path = runner.run_path(step)
        try:
            self._estimate = self.bench.estimate(runner.plan, runner.plan.profiles[step.index])
            data = load_run(path).data
        except StationError as exc:
            self.app.call_from_thread(
                self.query_one("#detail", Static).update, f"cannot show {path.name}: {exc}"
            )
            return
        trace = Trace(disp_mm=data["disp_mm"].to_numpy(), force_n=data["force_n"].to_numpy(),
                      direction=data["direction"].to_numpy())
        summary = self._summary(path)
        self.app.call_from_thread(self._show_review, trace, summary)

    def _show_review(self, trace, summary: str) -> None:
        if self.runner is None or self.runner.phase is not Phase.REVIEW or self._busy:
            return
        self.query_one("#plot", FDPlot).show(trace_series(trace, self._estimate))
        self.query_one("#detail", Static).update(summary)

    def _say(self, text: str, table: bool = False) -> None:
        self.query_one("#prompt", Static).update(text)
        if table:
            self.refresh_view()
            self.query_one("#prompt", Static).update(text)

    def _idle(self) -> None:
        self._busy = False
        self.refresh_view()

    def _summary(self, path) -> str:
        from station.workflow.analysis import review_summary

        try:
            return review_summary(path, self._estimate)
        except StationError as exc:
            return f"cannot summarize this run: {exc}"

    def _recorded(self, result, summary: str = "") -> None:
        self._busy = False
        self._show_trace(self.bench.trace())
        if summary:
            self.query_one("#detail", Static).update(summary)
        if result.status != "ok" and self._stop.is_set():
            self.notify(
                f"Recording stopped early ({result.cycles} cycles, {result.samples} samples "
                "kept). Enter records the cut again; a accepts it anyway, with a reason.",
                title="Recording stopped",
            )
        elif result.status != "ok":
            self.notify(
                f"{result.reason[:1].upper()}{result.reason[1:]}. Every sample received is kept "
                f"in the run (status '{result.status}'). Reconnect the rig if needed (screen 1); "
                "r retakes this cut.",
                title="Recording stopped",
                severity="warning",
                timeout=12,
            )
        self.refresh_view()

    def rig_changed(self) -> None:
        if self.is_mounted:
            self.refresh_view()
