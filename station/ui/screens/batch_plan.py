"""The Batch screen's plan actions: load, save, cuts × cycles, resume an interrupted batch."""

from __future__ import annotations

from pathlib import Path

from station.errors import StationError
from station.ui.dialogs.batch_picker import BatchPicker
from station.ui.dialogs.message import TextDialog
from station.ui.widgets.paths import short_path
from station.workflow.plan import BatchPlan, ProfileSpec, SideSpec, load_plan, next_label, save_plan
from station.workflow.runner import BatchRunner


class PlanActions:
    """Mixed into :class:`~station.ui.screens.batch.BatchScreen` (uses its ``app``,
    ``runner``, ``_busy``, ``refresh_view`` and ``show_review``)."""

    def _resumable(self) -> list[Path]:
        """Interrupted batches in the runs folder, other than the plan on screen."""
        plan = self.app.plan
        found = BatchRunner.find_resumable(self.app.runs_dir) if self.app.runs_dir.exists() else []
        return [p for p in found if plan is None or p.name != plan.name]

    def action_resume(self) -> None:
        """Choose which interrupted batch to resume (newest first)."""
        found = set(self._resumable())
        if not found or self.runner is not None:
            return
        batches = [b for b in BatchRunner.find_batches(self.app.runs_dir) if b.path in found]

        def chosen(path: Path | None) -> None:
            if path is not None and self.runner is None:
                self._resume(path)

        self.app.push_screen(BatchPicker("Resume which batch?", batches), chosen)

    def _resume(self, batch_dir: Path) -> None:
        try:
            self.app.runner = BatchRunner.resume(batch_dir)
        except StationError as exc:
            self.app.show_error(exc)
            return
        self.app.plan = self.app.runner.plan
        self.notify(f"Resumed batch {self.app.plan.name}.", title="Batch")
        self._tell_set_aside()
        self.refresh_view()
        self.show_review()

    def _tell_set_aside(self) -> None:
        moved = self.app.runner.set_aside if self.app.runner else ()
        if moved:
            self.notify(
                f"{len(moved)} recording(s) cut short by the interruption kept in "
                f"{short_path(self.app.runner.batch_dir / 'interrupted', 50)}; those cuts will be "
                "measured again.",
                title="Batch resumed", timeout=10,
            )

    def action_load(self) -> None:
        if self._busy:
            return

        def chosen(path: str | None) -> None:
            if not path:
                return
            try:
                self.app.plan = load_plan(Path(path).expanduser())
            except StationError as exc:
                self.app.show_error(exc)
                return
            self.app.runner = None
            self.refresh_view()

        self.app.push_screen(TextDialog("Load a batch plan", "Plan file (TOML):", "plan.toml"), chosen)

    def action_save(self) -> None:
        plan = self.app.plan
        if plan is None:
            return

        def chosen(path: str | None) -> None:
            if path:
                try:
                    saved = save_plan(plan, Path(path).expanduser())
                except StationError as exc:
                    self.app.show_error(exc)
                    return
                self.notify(f"Plan saved to {saved}")

        self.app.push_screen(
            TextDialog("Save the batch plan", "Plan file (TOML):", f"{plan.name}.toml"), chosen
        )

    def action_edit(self) -> None:
        plan = self.app.plan
        if plan is None or self.runner is not None:
            self.notify("Cuts and cycles can be changed before the batch starts.")
            return

        def chosen(text: str | None) -> None:
            if not text:
                return
            try:
                cuts, cycles = (int(v) for v in text.lower().replace("×", "x").split("x"))
                self.app.plan = plan.with_changes(cuts=cuts, cycles=cycles)
            except (ValueError, StationError):
                self.notify("Write it as cuts x cycles, e.g. 3 x 3.", severity="warning")
                return
            self.refresh_view()

        self.app.push_screen(
            TextDialog("Cuts × cycles", "Cuts per profile x cycles per cut:",
                       f"{plan.cuts} x {plan.cycles}"),
            chosen,
        )

    def action_add(self) -> None:
        """Add a profile to the plan: a file or a generator, 'double' for both sides."""
        if self.runner is not None:
            return

        def chosen(text: str | None) -> None:
            if not text or not text.strip():
                return
            words = text.split()
            symmetric = words[-1].lower() in ("double", "symmetric")
            if symmetric:
                words = words[:-1]
            try:
                side = SideSpec.parse(" ".join(words))
                plan = self.app.plan
                labels = [p.label for p in plan.profiles] if plan else []
                name = side.generator or Path(side.file).stem
                spec = ProfileSpec(next_label(labels), name, side, symmetric=symmetric)
                spec.build(plan.base_dir if plan else Path.cwd())  # refuse it now if it is bad
                if plan is None:
                    plan = BatchPlan(name="batch", profiles=(spec,), base_dir=Path.cwd())
                else:
                    plan = plan.with_changes(profiles=plan.profiles + (spec,))
            except StationError as exc:
                self.app.show_error(exc)
                return
            self.app.plan = plan
            self.refresh_view()
            self.notify(f"Added profile {spec.title}.")

        self.app.push_screen(
            TextDialog(
                "Add a profile",
                "A profile file (slider.svg, left.json) or a generator with options "
                "(sawtooth teeth=4 height_mm=0.8); end with 'double' for both sides.",
                placeholder="bump height_mm=1.0 double",
            ),
            chosen,
        )

    def action_drop(self) -> None:
        """Remove the last profile of the plan (before the batch starts)."""
        plan = self.app.plan
        if self.runner is not None or plan is None or len(plan.profiles) < 2:
            return
        self.app.plan = plan.with_changes(profiles=plan.profiles[:-1])
        self.refresh_view()
        self.notify(f"Removed profile {plan.profiles[-1].title}.")

    def action_only(self) -> None:
        """Keep only the first profile: a quick one-profile batch (three cuts by default)."""
        plan = self.app.plan
        if self.runner is not None or plan is None or len(plan.profiles) < 2:
            return
        self.app.plan = plan.with_changes(profiles=plan.profiles[:1])
        self.refresh_view()
        self.notify(f"The batch is now profile {plan.profiles[0].title} alone.")
