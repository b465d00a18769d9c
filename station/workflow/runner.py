"""The batch state machine: mount -> tare -> record -> review (accept/retake/flag) -> next.

:class:`BatchRunner` knows nothing of serial ports or screens: the app and the headless demo
do the I/O (mounting, taring, recording) and tell the runner what happened. After every
decision the runner rewrites ``batch-state.json`` in the batch folder (atomically), so a batch
interrupted by a crash resumes at the first cut that was not yet accepted or flagged; a cut
that was recorded but not yet reviewed resumes in review.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import asdict, dataclass, replace
from datetime import datetime, timezone
from enum import Enum
from pathlib import Path
from typing import Any

from station.errors import StationError, StorageError
from station.workflow.files import write_text_atomic
from station.workflow.plan import BatchPlan, PlanError, Step, load_plan

STATE_FILE = "batch-state.json"
PLAN_FILE = "plan.toml"
STATE_VERSION = 1
#: retaken recordings move here: kept, but out of the batch folder the report reads
RETAKEN_DIR = "retaken"
#: recordings found in the batch folder on resume that no cut refers to (cut short by a crash)
INTERRUPTED_DIR = "interrupted"


class Phase(str, Enum):
    """Where the current cut stands."""

    MOUNT = "mount"
    """Waiting for the technician to mount the sample."""
    TARE = "tare"
    """Sample mounted, slider at rest: zero the force."""
    RECORD = "record"
    """Recording press/release cycles."""
    REVIEW = "review"
    """Recorded: accept, retake or flag with a note."""
    DONE = "done"
    """Every cut is accepted or flagged."""


class StepStatus(str, Enum):
    PENDING = "pending"
    RECORDED = "recorded"
    ACCEPTED = "accepted"
    FLAGGED = "flagged"


#: the only run status that counts as a good cut without an override
RUN_OK = "ok"


@dataclass(frozen=True)
class Override:
    """A cut kept although its run did not end "ok": the technician's explicit decision."""

    reason: str
    """Why it is kept anyway, in the technician's words."""
    by: str = ""
    """Who decided (the plan's operator, or the user name)."""
    at: str = ""
    """When (ISO 8601 UTC)."""
    run_status: str = ""
    """The run's status that was overridden ("aborted", "failed", "incomplete", ...)."""

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Override:
        return cls(
            reason=str(d.get("reason", "")), by=str(d.get("by", "")), at=str(d.get("at", "")),
            run_status=str(d.get("run_status", "")),
        )


@dataclass(frozen=True)
class StepRecord:
    """What has happened to one cut."""

    status: StepStatus = StepStatus.PENDING
    run: str | None = None
    """The run file of this cut, relative to the batch folder."""
    note: str = ""
    retaken: tuple[str, ...] = ()
    """Earlier run files of this cut that were retaken (kept on disk, never overwritten)."""
    updated: str = ""
    """When this record last changed (ISO 8601 UTC)."""
    run_status: str = ""
    """The status the run file was written with ("ok", "aborted", "failed", "incomplete");
    "" for states written before it was recorded (then read from the run file)."""
    run_reason: str = ""
    """Why the run did not end "ok" (empty when it did)."""
    override: Override | None = None
    """Set when a cut whose run is not "ok" was kept anyway: who, when and why."""

    @property
    def finished(self) -> bool:
        return self.status in (StepStatus.ACCEPTED, StepStatus.FLAGGED)

    @property
    def good(self) -> bool:
        """The run ended "ok" (every cycle recorded, nothing lost)."""
        return self.run_status == RUN_OK

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["status"] = self.status.value
        d["retaken"] = list(self.retaken)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> StepRecord:
        return cls(
            status=StepStatus(d.get("status", "pending")),
            run=d.get("run"),
            note=str(d.get("note", "")),
            retaken=tuple(d.get("retaken", ())),
            updated=str(d.get("updated", "")),
            run_status=str(d.get("run_status", "")),
            run_reason=str(d.get("run_reason", "")),
            override=Override.from_dict(d["override"]) if d.get("override") else None,
        )


def times_text(n: int) -> str:
    return {1: "once", 2: "twice"}.get(n, f"{n} times")


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _user() -> str:
    import getpass

    try:
        return getpass.getuser()
    except (OSError, KeyError):
        return ""


def _run_file_status(path: Path) -> tuple[str, str]:
    """(status, reason) stored in a run file; ("unreadable", why) if it cannot be read."""
    from station.storage.listing import read_info

    info = read_info(path)
    return (info.status or "unknown"), (info.error or info.status_reason)


@dataclass(frozen=True)
class BatchInfo:
    """One batch folder as a picker lists it."""

    path: Path
    name: str
    finished: bool
    done: int
    """Cuts accepted or flagged."""
    total: int
    overrides: int
    """Cuts kept by an override although their run is not "ok"."""
    changed: str
    """When its state last changed (ISO 8601 UTC)."""


class TransitionError(PlanError):
    """An action that does not fit the batch's current phase (a bug or a double key press)."""

    title = "Batch"


class NotGoodError(TransitionError):
    """Accepting a cut whose run is not "ok" without an override (a reason)."""

    title = "Not a good cut"


class BatchRunner:
    """Runs one batch plan in its folder ``runs_dir/<plan.name>``.

    Use :meth:`open` to start a batch or resume the one already in that folder.
    """

    def __init__(
        self, plan: BatchPlan, batch_dir: Path, records: dict[str, StepRecord],
        *, read_only: bool = False,
    ):
        self.read_only = read_only
        """A view of a batch (Compare on a finished batch): it never writes its state."""
        self.plan = plan
        self.batch_dir = Path(batch_dir)
        self._steps = plan.steps()
        self._records = {s.key: records.get(s.key, StepRecord()) for s in self._steps}
        self._phase = Phase.MOUNT
        self._index = 0
        self.set_aside: tuple[str, ...] = ()
        """Run files moved to ``interrupted/`` when this batch was resumed."""
        self._seek()

    # -- opening ------------------------------------------------------------------------------
    @classmethod
    def open(cls, plan: BatchPlan, runs_dir: str | Path) -> BatchRunner:
        """Start ``plan`` in ``runs_dir/<plan.name>``, or resume it if that folder has a state."""
        batch_dir = Path(runs_dir) / plan.name
        if (batch_dir / STATE_FILE).exists():
            runner = cls.resume(batch_dir)
            if runner.plan.to_dict() != plan.with_absolute_files().to_dict():
                # A different plan under the same name: resuming would mix two batches.
                raise PlanError(
                    f"the folder {batch_dir} already holds a different batch named "
                    f"{plan.name!r}; resume it or give the new plan another name"
                )
            return runner
        runner = cls(plan, batch_dir, {})
        runner._save_plan()
        runner._save()
        return runner

    @classmethod
    def resume(cls, batch_dir: str | Path) -> BatchRunner:
        """Reopen the batch in ``batch_dir`` where it stopped."""
        runner = cls.view(batch_dir, read_only=False)
        runner.set_aside = runner._set_aside_orphans()
        return runner

    @classmethod
    def view(cls, batch_dir: str | Path, *, read_only: bool = True) -> BatchRunner:
        """The batch in ``batch_dir`` as it stands, to read (compare, list): nothing is
        moved or written."""
        batch_dir = Path(batch_dir)
        state_path = batch_dir / STATE_FILE
        try:
            state = json.loads(state_path.read_text(encoding="utf-8"))
        except FileNotFoundError as exc:
            raise PlanError(f"{batch_dir} holds no batch to resume (no {STATE_FILE})") from exc
        except (OSError, ValueError) as exc:
            raise StorageError(f"the batch state {state_path} is unreadable: {exc}") from exc
        plan = load_plan(batch_dir / PLAN_FILE)
        records = {k: StepRecord.from_dict(v) for k, v in state.get("steps", {}).items()}
        return cls(plan, batch_dir, records, read_only=read_only)

    def _set_aside_orphans(self) -> tuple[str, ...]:
        """Move run files that no cut refers to (a recording cut short by a crash or by
        quitting) into ``interrupted/``, so the batch and its report hold only its cuts."""
        referenced = {r.run for r in self._records.values() if r.run}
        moved = []
        for path in sorted(self.batch_dir.glob("*.h5")):
            if path.name in referenced:
                continue
            dst = self.batch_dir / INTERRUPTED_DIR / path.name
            try:
                dst.parent.mkdir(exist_ok=True)
                if not dst.exists():
                    os.replace(path, dst)
                    moved.append(f"{INTERRUPTED_DIR}/{path.name}")
            except OSError:
                continue  # left in place: the report will show it, nothing is lost
        if moved:
            self._recover(self.batch_dir / INTERRUPTED_DIR)
        return tuple(moved)

    @staticmethod
    def _recover(folder: Path) -> None:
        """Finalize files a dead writer left open (marked ``incomplete``, data kept)."""
        from station.storage.recovery import recover

        try:
            recover(folder)
        except StationError:
            pass  # `station recover` can still do it; the data is in the file either way

    @staticmethod
    def find_batches(runs_dir: str | Path) -> list[BatchInfo]:
        """Every batch folder under ``runs_dir`` (finished or not), newest change first."""
        found = []
        for state_path in Path(runs_dir).glob(f"*/{STATE_FILE}"):
            try:
                state = json.loads(state_path.read_text(encoding="utf-8"))
                changed = state_path.stat().st_mtime
            except (OSError, ValueError):
                continue
            steps = [StepRecord.from_dict(v) for v in state.get("steps", {}).values()]
            found.append(BatchInfo(
                path=state_path.parent, name=str(state.get("batch", state_path.parent.name)),
                finished=bool(state.get("finished", False)),
                done=sum(r.finished for r in steps), total=len(steps),
                overrides=sum(r.finished and r.override is not None for r in steps),
                changed=datetime.fromtimestamp(changed, timezone.utc).isoformat(timespec="seconds"),
            ))
        return sorted(found, key=lambda b: b.changed, reverse=True)

    @staticmethod
    def decisions(runs_dir: str | Path) -> dict[Path, StepRecord]:
        """What each batch under ``runs_dir`` decided about its run files (resolved path ->
        the cut's record: accepted, flagged, with or without an override)."""
        found: dict[Path, StepRecord] = {}
        for state_path in Path(runs_dir).glob(f"*/{STATE_FILE}"):
            try:
                state = json.loads(state_path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            for value in state.get("steps", {}).values():
                rec = StepRecord.from_dict(value)
                if rec.run:
                    found[(state_path.parent / rec.run).resolve()] = rec
        return found

    @staticmethod
    def find_resumable(runs_dir: str | Path) -> list[Path]:
        """Batch folders under ``runs_dir`` that have unfinished cuts, newest first."""
        found = []
        for state_path in Path(runs_dir).glob(f"*/{STATE_FILE}"):
            try:
                state = json.loads(state_path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            if not state.get("finished", False):
                found.append(state_path.parent)
        return sorted(found, key=lambda p: (p / STATE_FILE).stat().st_mtime, reverse=True)

    # -- reading ------------------------------------------------------------------------------
    @property
    def phase(self) -> Phase:
        return self._phase

    @property
    def step(self) -> Step | None:
        """The cut being worked on (None when the batch is done)."""
        return None if self._phase is Phase.DONE else self._steps[self._index]

    @property
    def steps(self) -> tuple[Step, ...]:
        return self._steps

    def record(self, step: Step) -> StepRecord:
        return self._records[step.key]

    @property
    def progress(self) -> tuple[int, int]:
        """(cuts accepted or flagged, cuts in the batch)."""
        return sum(r.finished for r in self._records.values()), len(self._steps)

    @property
    def finished(self) -> bool:
        return self._phase is Phase.DONE

    def run_path(self, step: Step) -> Path | None:
        run = self._records[step.key].run
        return None if run is None else self.batch_dir / run

    def accepted_runs(self) -> list[Path]:
        """The run files that make up the batch (accepted and flagged cuts)."""
        return [
            self.batch_dir / r.run
            for r in self._records.values()
            if r.finished and r.run is not None
        ]

    def prompt(self) -> str:
        """What the technician should do now, in one line."""
        step = self.step
        if step is None:
            done, total = self.progress
            return f"Batch {self.plan.name} finished: {done} of {total} cuts measured."
        spec = self.plan.profiles[step.index]
        where = f"profile {spec.label} ({spec.name}), cut {step.cut} of {step.cuts}"
        if self._phase is Phase.REVIEW:
            problem = self.review_problem(step)
            if problem is not None:
                return (
                    f"Cut {step.label}{step.cut} is not a good cut: {problem}. Enter retakes "
                    "it; a accepts it anyway (asks why, recorded as an override)."
                )
        return {
            Phase.MOUNT: f"Mount {where}, leave it at rest, then press Enter.",
            Phase.TARE: f"Leave {where} at rest; press Enter to tare.",
            Phase.RECORD: f"Press and release {where} {times_text(self.plan.cycles)}.",
            Phase.REVIEW: f"Review {where}: Enter accepts, r retakes, f flags with a note.",
        }[self._phase]

    def sample_id(self, step: Step | None = None) -> str:
        """The sample ID stored in the run file: the profile, ``<label>-<name>`` (the cut
        number is stored beside it, and the report groups a profile's cuts by sample)."""
        step = step or self.step
        if step is None:
            raise TransitionError("the batch is finished")
        name = re.sub(r"[^A-Za-z0-9_-]+", "-", self.plan.profiles[step.index].name).strip("-")
        return f"{step.label}-{name}" if name else step.label

    # -- transitions --------------------------------------------------------------------------
    def mounted(self) -> None:
        """The sample is mounted."""
        self._expect(Phase.MOUNT)
        self._phase = Phase.TARE

    def tared(self) -> None:
        """The force is zeroed; recording may start."""
        self._expect(Phase.TARE)
        self._phase = Phase.RECORD

    def recorded(self, run_path: str | Path, *, status: str | None = None, reason: str = "") -> None:
        """The cut's run file is written with ``status`` (read from the file when None);
        review it. Only an "ok" run can be accepted without an override."""
        self._expect(Phase.RECORD)
        step = self._steps[self._index]
        rel = self._relative(Path(run_path))
        if status is None:
            status, reason = _run_file_status(self.batch_dir / rel)
        rec = self._records[step.key]
        self._set(step, replace(rec, status=StepStatus.RECORDED, run=rel, run_status=status,
                                run_reason=reason if status != RUN_OK else "", override=None))
        self._phase = Phase.REVIEW

    def recording_failed(self) -> None:
        """Recording stopped without a usable run: back to tare, same cut."""
        self._expect(Phase.RECORD)
        self._phase = Phase.TARE

    def review_problem(self, step: Step | None = None) -> str | None:
        """Why the cut under review is not a good cut ("the run is aborted: …"), or None."""
        step = step or self.step
        if step is None:
            return None
        rec = self._records[step.key]
        if rec.run is None:
            return None
        if not rec.run_status:  # a state written before run statuses were kept
            status, reason = _run_file_status(self.batch_dir / rec.run)
            rec = replace(rec, run_status=status, run_reason=reason)
            self._records[step.key] = rec
        if rec.good:
            return None
        return f"the run is {rec.run_status}" + (f": {rec.run_reason}" if rec.run_reason else "")

    def accept(self, note: str = "", *, override: str | None = None, by: str = "") -> None:
        """Accept the cut under review. A run that is not "ok" is accepted only with an
        ``override`` (the reason it is kept anyway), recorded with ``by`` and the time."""
        self._expect(Phase.REVIEW)
        step = self._steps[self._index]
        problem = self.review_problem(step)
        if problem is not None and not (override and override.strip()):
            raise NotGoodError(
                f"cut {step.label}{step.cut} is not a good cut ({problem}); retake it, or "
                "accept it anyway with a reason (recorded as an override)"
            )
        self._review(StepStatus.ACCEPTED, note, self._override(step, override, by, problem))

    def flag(self, note: str, *, by: str = "") -> str | None:
        """Keep the cut but mark it for attention, with a note saying why.

        A cut whose run is not "ok" is kept with the note as its override reason. The note
        and flag are also written into the run file; if that fails (returned as a message)
        the batch state still holds them."""
        note = note.strip() or "flagged"
        step = self._steps[self._index]
        self._expect(Phase.REVIEW)
        problem = self.review_problem(step)
        self._review(StepStatus.FLAGGED, note, self._override(step, note, by, problem))
        return self._annotate(self.batch_dir / self._records[step.key].run, note, True)

    def _override(self, step: Step, reason: str | None, by: str, problem: str | None):
        if problem is None:
            return None
        return Override(
            reason=(reason or "").strip(), by=by or self.plan.operator or _user(), at=_now(),
            run_status=self._records[step.key].run_status,
        )

    def retake(self) -> str | None:
        """Set this recording aside and record the same cut again.

        The run file is kept, moved into ``retaken/`` in the batch folder with a note, so
        the batch's report leaves it out. Returns a message if the file could not be moved.
        """
        self._expect(Phase.REVIEW)
        step = self._steps[self._index]
        rec = self._records[step.key]
        problem = None
        moved = rec.run
        if rec.run:
            src = self.batch_dir / rec.run
            dst = self.batch_dir / RETAKEN_DIR / src.name
            try:
                dst.parent.mkdir(exist_ok=True)
                if not dst.exists():
                    os.replace(src, dst)
                    moved = f"{RETAKEN_DIR}/{src.name}"
            except OSError as exc:
                problem = f"could not move {src.name} aside: {exc.strerror or exc}"
        retaken = rec.retaken + ((moved,) if moved else ())
        self._set(step, replace(rec, status=StepStatus.PENDING, run=None, retaken=retaken,
                                run_status="", run_reason="", override=None))
        self._phase = Phase.TARE
        if moved and moved.startswith(RETAKEN_DIR):
            problem = self._annotate(self.batch_dir / moved, "retaken", None) or problem
        return problem

    @staticmethod
    def _annotate(path: Path, note: str, flagged: bool | None) -> str | None:
        from station.storage.reader import set_run_note

        try:
            set_run_note(path, note, flagged)
        except StationError as exc:
            return f"the note is kept in the batch, not in {path.name}: {exc}"
        return None

    def last_retaken(self, step: Step | None = None) -> Path | None:
        step = step or self.step
        if step is None:
            return None
        retaken = self._records[step.key].retaken
        return self.batch_dir / retaken[-1] if retaken else None

    # -- internals ----------------------------------------------------------------------------
    def _review(self, status: StepStatus, note: str, override: Override | None = None) -> None:
        self._expect(Phase.REVIEW)
        step = self._steps[self._index]
        rec = self._records[step.key]
        self._set(step, replace(rec, status=status, note=note, override=override))
        self._seek()

    def _seek(self) -> None:
        """Move to the first unfinished cut; resume a recorded, unreviewed cut in review."""
        for i, step in enumerate(self._steps):
            rec = self._records[step.key]
            if not rec.finished:
                self._index = i
                recorded = rec.status is StepStatus.RECORDED and rec.run is not None
                self._phase = Phase.REVIEW if recorded else Phase.MOUNT
                return
        self._index = len(self._steps) - 1
        self._phase = Phase.DONE
        self._save()

    def _expect(self, phase: Phase) -> None:
        if self._phase is not phase:
            raise TransitionError(
                f"the batch is at {self._phase.value}, not {phase.value}; nothing was changed"
            )

    def _relative(self, path: Path) -> str:
        try:
            return str(path.resolve().relative_to(self.batch_dir.resolve()))
        except ValueError:
            return str(path.resolve())

    def _set(self, step: Step, rec: StepRecord) -> None:
        self._records[step.key] = replace(rec, updated=_now())
        self._save()

    def _save(self) -> None:
        if self.read_only:
            return
        state = {
            "schema": "station-batch-state",
            "version": STATE_VERSION,
            "batch": self.plan.name,
            "finished": all(r.finished for r in self._records.values()),
            "steps": {k: r.to_dict() for k, r in self._records.items()},
        }
        write_text_atomic(self.batch_dir / STATE_FILE, json.dumps(state, indent=2) + "\n")

    def _save_plan(self) -> None:
        write_text_atomic(self.batch_dir / PLAN_FILE, self.plan.with_absolute_files().to_toml())
