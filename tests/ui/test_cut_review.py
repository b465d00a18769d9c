"""Only good cuts count, driven through the app: on the virtual rig, quitting during a
recording asks first, the batch picker resumes it and the aborted cut is not accepted by
Enter (Enter retakes it); offline, on real run files, a bad cut is kept only by an override
with a reason, stored in the batch state."""

from __future__ import annotations

import asyncio
import json
import time
from pathlib import Path

from station.storage.reader import load_run
import station.ui.app as app_module
from station.ui.app import StationApp
from station.ui.dialogs.batch_picker import BatchPicker
from station.ui.dialogs.message import ConfirmDialog, TextDialog
from station.workflow.bench import Bench
from station.workflow.demo import demo_plan
from station.workflow.runner import STATE_FILE, Phase
from station.workflow.virtual import HEADLESS_PACE, VirtualBench


class _App(StationApp):
    """The app, keeping every notification it showed (they expire on screen)."""

    CSS_PATH = str(Path(app_module.__file__).with_name("app.tcss"))  # relative to the app

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.told: list[str] = []

    def notify(self, message, *args, **kwargs) -> None:
        self.told.append(str(message))
        super().notify(message, *args, **kwargs)

    def on_worker_state_changed(self, event) -> None:
        if event.state.name in ("ERROR", "CANCELLED"):
            self.told.append(f"worker {event.worker.name} {event.state.name}: {event.worker.error!r}")
        super().on_worker_state_changed(event)


def _app(runs_dir, plan=None) -> StationApp:
    virtual = VirtualBench(seed=1, time_scale=3.0, pace=HEADLESS_PACE)
    bench = Bench(runs_dir, virtual=virtual, port_lister=lambda: [], reconnect_timeout_s=1.5)
    return _App(bench, plan=plan, start="batch")


def _plan():
    # cycles enough that the recording is still running while the test quits (at 3x, two
    # cycles ended before the quit dialog on a loaded machine); the test never waits for them
    plan = demo_plan(cuts=2, cycles=50, name="goodcuts")
    return plan.with_changes(profiles=plan.profiles[:1])


async def _until(pilot, condition, what, timeout_s=180.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        await pilot.pause(0.05)
    raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what} "
                         f"(screen: {type(pilot.app.screen).__name__}; "
                         f"phase: {pilot.app.runner and pilot.app.runner.phase}; "
                         f"prompt: {_prompt(pilot.app) if hasattr(pilot.app.screen, 'refresh_view') else ''}; "
                         f"workers: {[(w.name, w.state.name) for w in pilot.app.workers]}; "
                         f"told: {pilot.app.told})")


def _prompt(app) -> str:
    return str(app.screen.query_one("#prompt").render())


def _state(runs, batch="goodcuts"):
    return json.loads((runs / batch / STATE_FILE).read_text())["steps"]


def _reviewing(app) -> bool:
    """The cut is recorded and the screen shows its review (the worker has finished)."""
    return (app.runner is not None and app.runner.phase is Phase.REVIEW
            and "Review" in _prompt(app) or "not a good cut" in _prompt(app))


def test_quit_asks_and_a_resumed_aborted_cut_is_retaken(tmp_path, quick_pilot):
    asyncio.run(_flow(tmp_path / "runs"))


async def _flow(runs):
    app = _app(runs, plan=_plan())
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, "the rig to connect")
        await _until(pilot, lambda: app.bench.readout().rate_sps > 0, "the rig's samples")
        await pilot.press("enter")  # tare + record cut 1
        await _until(pilot, lambda: app.bench.recording, "the recording to start")
        await pilot.press("q")
        await _until(pilot, lambda: isinstance(app.screen, ConfirmDialog), "the quit question")
        await pilot.press("escape")  # no: keep recording
        await _until(pilot, lambda: not isinstance(app.screen, ConfirmDialog), "the dialog to close")
        assert app.is_running and app.bench.recording
        await pilot.press("q")
        await _until(pilot, lambda: isinstance(app.screen, ConfirmDialog), "the quit question again")
        await pilot.press("y")
        await _until(pilot, lambda: not app.is_running, "the app to quit")
    runs_h5 = sorted((runs / "goodcuts").rglob("*.h5"))
    assert [load_run(p).status for p in runs_h5] == ["aborted"]  # stored, as before

    app = _app(runs)  # reopened with no plan: u offers the interrupted batch
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, "the rig to connect")
        await _until(pilot, lambda: app.bench.readout().rate_sps > 0, "the rig's samples")
        await pilot.press("u")
        await _until(pilot, lambda: isinstance(app.screen, BatchPicker), "the batch picker")
        assert "goodcuts" in str(app.screen.query_one("#batches").get_option_at_index(0).prompt)
        await pilot.press("enter")
        await _until(pilot, lambda: app.runner is not None, "the batch to resume")
        if app.runner.phase is Phase.REVIEW:  # the aborted run was recorded before the quit
            assert "is not a good cut: the run is aborted" in _prompt(app)
            await _until(pilot, lambda: "samples" in str(app.screen.query_one("#detail").render()),
                         "the resumed review's summary")
            await pilot.press("enter")  # Enter retakes a bad cut, it never accepts it
            assert app.runner.phase is Phase.TARE
            assert _state(runs)["A/1"]["status"] == "pending"
        assert app.runner.phase in (Phase.TARE, Phase.MOUNT) and app.runner.step.cut == 1
    steps = _state(runs)
    assert steps["A/1"]["status"] == "pending" and steps["A/1"]["override"] is None
    kept = list((runs / "goodcuts").glob("retaken/*.h5")) + list((runs / "goodcuts").glob("interrupted/*.h5"))
    assert [load_run(p).status for p in kept] == ["aborted"]  # set aside, never counted


def test_a_bad_cut_is_kept_only_with_a_reason(tmp_path):
    """Offline, on a batch folder whose last cut was recorded 'aborted' (real run files)."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from batch_files import make_batch

    runs = tmp_path / "runs"
    runner = make_batch(runs, bad_last="aborted", decide_last=False)
    asyncio.run(_override(runs, runner.plan))


async def _override(runs, plan):
    from station.ui.app import StationApp as Plain

    app = Plain(Bench(runs, port_lister=lambda: []), plan=plan, start="batch", connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # the plan was started before: resume it, in review
        await _until(pilot, lambda: app.runner is not None and app.runner.phase is Phase.REVIEW,
                     "the review of cut 2")
        assert "Cut A2 is not a good cut: the run is aborted" in _prompt(app)
        await pilot.press("a")
        await _until(pilot, lambda: isinstance(app.screen, TextDialog), "the override dialog")
        await pilot.press("enter")  # no reason: nothing changes
        await _until(pilot, lambda: not isinstance(app.screen, TextDialog), "the dialog to close")
        assert app.runner.phase is Phase.REVIEW
        assert _state(runs, "layout")["A/2"]["status"] == "recorded"
        await pilot.press("a")
        await _until(pilot, lambda: isinstance(app.screen, TextDialog), "the override dialog")
        app.screen.query_one("#text").value = "two cycles are enough here"
        await pilot.press("enter")
        await _until(pilot, lambda: app.runner.finished, "the batch to finish")
        assert str(app.screen.query_one("#detail").render()).strip() == ""  # no stale summary
    steps = _state(runs, "layout")
    assert steps["A/2"]["status"] == "accepted" and steps["A/2"]["run_status"] == "aborted"
    assert steps["A/2"]["override"]["reason"] == "two cycles are enough here"
    assert steps["A/2"]["override"]["by"] == "demo"  # the plan's operator
