"""The bench flows, driven by Pilot against the virtual rig (the real firmware on a pty).

The virtual hand is brisk (the headless demo's pace) and starts on the recording's first
sample, so a cut takes a few seconds; everything else is the real app, the real files.
"""

from __future__ import annotations

import asyncio
import time

from station.storage.reader import load_run
from station.ui.app import StationApp
from station.workflow.bench import Bench
from station.workflow.demo import demo_plan
from station.workflow.runner import Phase
from station.workflow.virtual import HEADLESS_PACE, VirtualBench


#: the rig's clock against the wall: 1, so that the firmware emulated in this process needs
#: no more CPU than a real rig's data does (at 3x, on a loaded machine, it fell behind: sparse
#: samples, the force and the displacement of a sample read further apart, poor spring fits)
TIME_SCALE = 1.0


def _app(runs_dir, *, plan=None, start="batch", faults=None, reconnect_timeout_s=1.5) -> StationApp:
    virtual = VirtualBench(seed=1, time_scale=TIME_SCALE, pace=HEADLESS_PACE, faults=faults)
    bench = Bench(runs_dir, virtual=virtual, port_lister=lambda: [], reconnect_timeout_s=reconnect_timeout_s)
    return StationApp(bench, plan=plan, start=start)


def _one_profile(cuts=3, cycles=1, name="flow"):
    plan = demo_plan(cuts=cuts, cycles=cycles, name=name)
    return plan.with_changes(profiles=plan.profiles[:1])


async def _until(pilot, condition, timeout_s=60.0, what="condition"):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        await pilot.pause(0.05)
    app = pilot.app
    raise AssertionError(
        f"timed out waiting for {what} (screen: {app.screen.__class__.__name__}; "
        f"recording: {app.bench.recording_state()}; phase: {getattr(app.runner, 'phase', None)}; "
        f"notes: {_messages(app)[-3:]})"
    )


def _shows(app, selector: str) -> bool:
    """The current screen has a widget matching ``selector`` (a dialog is open)."""
    return bool(app.screen.query(selector))


def _reviewing(app) -> bool:
    """The cut is recorded and the screen asks for the review (the worker has finished)."""
    screen = app.screen
    return (
        app.runner is not None and app.runner.phase is Phase.REVIEW
        and any(w in str(screen.query_one("#prompt").render())
                for w in ("Enter accepts", "not a good cut"))  # a bad cut: Enter retakes
    )


def _recording_samples(app) -> int:
    """Samples of the recording in progress on the live trace (0 while none is)."""
    return app.bench.trace().samples if app.bench.recording_state()[0] == "running" else 0


def _messages(app) -> list[str]:
    return [n.message for n in app._notifications]


def test_connect_and_tare(tmp_path, quick_pilot):
    asyncio.run(_test_connect_and_tare(tmp_path))


async def _test_connect_and_tare(tmp_path):
    app = _app(tmp_path / "runs", plan=_one_profile(), start="rig")
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await _until(pilot, lambda: app.bench.readout().rate_sps > 0, what="a sample rate")
        assert "station-rig" in str(app.screen.query_one("#identity").render())
        await pilot.press("t")
        await _until(pilot, lambda: any("Force zeroed" in m for m in _messages(app)), what="tare")
    assert not app.bench.connected  # the app closed the rig on unmount


def test_one_profile_batch_with_retake_flag_and_report(tmp_path, quick_pilot):
    asyncio.run(_test_one_profile_batch_with_retake_flag_and_report(tmp_path))


async def _test_one_profile_batch_with_retake_flag_and_report(tmp_path):
    runs = tmp_path / "runs"
    app = _app(runs, plan=_one_profile())
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        prompt = lambda: str(app.screen.query_one("#prompt").render())  # noqa: E731
        assert "Mount profile A (bumps), cut 1 of 3" in prompt()

        await pilot.press("enter")  # tare + record cut 1
        await pilot.press("3")  # watch it on the Live screen: state, mounted profile, estimate
        state = lambda: str(app.screen.query_one("#live-state").render())  # noqa: E731
        # the live curve of the recording, kept on show after it ends (until the next mount)
        pressed = lambda: (app.bench.trace().direction > 0).any()  # noqa: E731
        await _until(pilot, lambda: "A (bumps) cut 1" in state() and pressed(), what="a press")
        assert app.bench.mounted_estimate is not None
        await pilot.press("2")
        await _until(pilot, lambda: _reviewing(app), what="cut 1 recorded")
        assert "Enter accepts" in prompt()
        await pilot.press("r")  # retake cut 1
        await _until(pilot, lambda: app.runner.phase is Phase.TARE, what="the retake's tare")
        await pilot.press("enter")
        await _until(pilot, lambda: _reviewing(app), what="cut 1 retaken")
        await pilot.press("enter")  # accept
        await _until(pilot, lambda: "cut 2 of 3" in prompt(), what="cut 2 asked for")

        await pilot.press("enter")
        await _until(pilot, lambda: _reviewing(app), what="cut 2 recorded")
        await pilot.press("f")
        await _until(pilot, lambda: _shows(app, "#text"), what="the note dialog")
        app.screen.query_one("#text").value = "burr on edge"
        await pilot.press("enter")  # the note dialog
        await _until(pilot, lambda: not _shows(app, "#text") and "cut 3 of 3" in prompt(), what="cut 3 asked for")

        await pilot.press("enter")
        await _until(pilot, lambda: _reviewing(app), what="cut 3 recorded")
        await pilot.press("enter")
        await _until(pilot, lambda: app.runner.finished and "finished" in prompt(), what="the batch finished")
        await pilot.press("enter")  # write the report
        await _until(pilot, lambda: app.last_report is not None, timeout_s=60, what="the report")
        assert app.last_report.exists()
        assert app.last_report.name in str(app.screen.query_one("#report-text").render())  # shortened path

        await pilot.press("4")  # Runs: the three cuts and the retaken recording
        await _until(pilot, lambda: _shows(app, "#runs") and app.screen.query_one("#runs").row_count == 4,
                     what="the runs listed")
        await pilot.press("enter")
        meta = lambda: str(app.screen.query_one("#run-meta").render())  # noqa: E731
        await _until(pilot, lambda: _shows(app, "#run-meta") and "A-bumps" in meta(), what="a run opened")
        assert "status" in meta()

    batch = runs / "flow"
    kept = sorted(batch.glob("*.h5"))
    assert len(kept) == 3
    assert len(list((batch / "retaken").glob("*.h5"))) == 1
    runs_ = [load_run(p) for p in kept]
    assert all(r.status == "ok" for r in runs_)
    assert [int(r.meta["cut"]) for r in runs_] == [1, 2, 3]
    flagged = [r for r in runs_ if r.meta.get("flagged")]
    assert len(flagged) == 1 and flagged[0].meta["note"] == "burr on edge"
    assert all(len(r.data) > 50 and r.data["disp_mm"].max() > 5 for r in runs_), [
        (r.meta["cut"], len(r.data), float(r.data["disp_mm"].max()), r.meta.get("status_reason")) for r in runs_]


def test_resume_after_a_crash(tmp_path, quick_pilot):
    asyncio.run(_test_resume_after_a_crash(tmp_path))


async def _test_resume_after_a_crash(tmp_path):
    runs = tmp_path / "runs"
    plan = _one_profile(name="crashy")
    app = _app(runs, plan=plan)
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("enter")
        await _until(pilot, lambda: _reviewing(app), what="cut 1 recorded")
        await pilot.press("enter")
        await pilot.press("enter")
        await _until(pilot, lambda: _reviewing(app), what="cut 2 recorded")
    # The app is gone before cut 2 was reviewed; only the files remain.

    again = _app(runs, plan=plan)
    async with again.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: again.bench.connected, what="the rig to connect")
        prompt = lambda: str(again.screen.query_one("#prompt").render())  # noqa: E731
        assert "started before" in prompt()
        await pilot.press("enter")  # resume
        await _until(pilot, lambda: again.runner.phase is Phase.REVIEW and again.runner.step.cut == 2,
                     what="cut 2 in review")
        await pilot.press("enter")  # accept cut 2
        await _until(pilot, lambda: "cut 3 of 3" in prompt(), what="cut 3 asked for")
        assert again.runner.progress == (2, 3)


def test_rig_unplugged_mid_run_keeps_the_data_and_says_so(tmp_path, quick_pilot):
    asyncio.run(_test_rig_unplugged_mid_run_keeps_the_data_and_says_so(tmp_path))


async def _test_rig_unplugged_mid_run_keeps_the_data_and_says_so(tmp_path):
    runs = tmp_path / "runs"
    app = _app(runs, plan=_one_profile(cycles=3, name="unplug"), faults="down_s=60")
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("enter")
        await _until(pilot, lambda: _recording_samples(app) > 20, what="a recording under way")
        app.bench.virtual.rig.unplug()
        await _until(pilot, lambda: _reviewing(app), timeout_s=60, what="the run to end")
        await _until(pilot, lambda: "lost" in str(app.screen.query_one("RigStatus").render()),
                     what="the status line to say so")
        await _until(pilot, lambda: any("disconnected" in m for m in _messages(app)),
                     what="the disconnect notification")
        assert not any("Traceback" in m for m in _messages(app))
    (path,) = (runs / "unplug").glob("*.h5")
    run = load_run(path)
    assert run.status in ("aborted", "failed") and "disconnected" in run.meta["status_reason"]
    assert len(run.data) > 0


def test_rig_back_within_the_run_continues_it(tmp_path, quick_pilot):
    asyncio.run(_test_rig_back_within_the_run_continues_it(tmp_path))


async def _test_rig_back_within_the_run_continues_it(tmp_path):
    runs = tmp_path / "runs"
    app = _app(runs, plan=_one_profile(cycles=2, name="blip"), faults="down_s=0.3")
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("enter")
        await _until(pilot, lambda: _recording_samples(app) > 20, what="a recording under way")
        app.bench.virtual.rig.unplug()
        await _until(pilot, lambda: _reviewing(app), timeout_s=60, what="the run to end")
    (path,) = (runs / "blip").glob("*.h5")
    run = load_run(path)
    assert run.status == "ok"
    kinds = set(run.events["kind"]) if len(run.events) else set()
    assert {"disconnect", "reconnect"} <= kinds


def test_closing_the_app_while_a_recording_reconnects_ends_it_first(tmp_path, quick_pilot):
    asyncio.run(_test_closing_the_app_while_a_recording_reconnects_ends_it_first(tmp_path))


async def _test_closing_the_app_while_a_recording_reconnects_ends_it_first(tmp_path):
    import threading

    runs = tmp_path / "runs"
    # unplugged for good, and a reconnect wait far longer than the test
    app = _app(runs, plan=_one_profile(cycles=50, name="quit"), faults="down_s=600", reconnect_timeout_s=600)
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("enter")
        await _until(pilot, lambda: _recording_samples(app) > 20, what="a recording under way")
        app.bench.virtual.rig.unplug()
        await _until(pilot, lambda: app.bench.recording_state()[0] == "reconnecting", what="the reconnect")
    # the app closed the bench on unmount: the recording ended before the client was closed
    assert not [t for t in threading.enumerate() if t.name in ("acquisition", "bench-monitor") and t.is_alive()]
    (path,) = (runs / "quit").glob("*.h5")
    run = load_run(path)
    assert run.status == "aborted" and "closed" in run.meta["status_reason"]
    assert len(run.data) > 20 and "disconnect" in set(run.events["kind"])


def test_guided_calibration_on_the_virtual_rig(tmp_path, quick_pilot):
    asyncio.run(_test_guided_calibration_on_the_virtual_rig(tmp_path))


async def _test_guided_calibration_on_the_virtual_rig(tmp_path):
    from station.acquire.config import StationConfig

    app = _app(tmp_path / "runs", plan=_one_profile(), start="rig")
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("c")  # force: unloaded, then a 200 g mass
        await _until(pilot, lambda: _shows(app, "#cal-title"), what="the force calibration dialog")
        await pilot.press("enter")
        await _until(pilot, lambda: "step 2 of 2" in str(app.screen.query_one("#cal-title").render()),
                     what="step 2")
        app.screen.query_one("#cal-value").value = "200"
        await pilot.press("enter")
        await _until(pilot, lambda: type(app.screen).__name__ == "RigScreen", what="the dialog to close")

        await pilot.press("d")  # displacement: stops at 0 and 10 mm
        await _until(pilot, lambda: _shows(app, "#cal-title"), what="the displacement calibration dialog")
        await pilot.press("enter")
        await _until(pilot, lambda: "step 2 of 2" in str(app.screen.query_one("#cal-title").render()),
                     what="step 2")
        await pilot.press("enter")
        await _until(pilot, lambda: type(app.screen).__name__ == "RigScreen", what="the dialog to close")
        await _until(pilot, lambda: any(n.title == "Calibration saved" for n in app._notifications),
                     what="the calibration notification")

    config = StationConfig.load()  # STATION_CONFIG points into tmp_path
    force = config.force_calibration()
    assert force.method.startswith("two-point")
    # the virtual Vernier follows the stock calibration: -4.9 N/V
    assert abs(force.slope_n_per_v + 4.9) < 0.05
    disp = config.displacement_calibration()
    assert disp.method.startswith("two-point")
    # 0 and 10 mm on the virtual pot: 30 mm per unit ratio, within its 0.15 % S-curve
    assert abs(disp.slope_mm - 30.0) < 0.5


def test_plan_a_batch_and_save_it(tmp_path, quick_pilot):
    asyncio.run(_test_plan_a_batch_and_save_it(tmp_path))


async def _test_plan_a_batch_and_save_it(tmp_path):
    from station.workflow.plan import load_plan

    bench = Bench(tmp_path / "runs", port_lister=lambda: [])
    app = StationApp(bench, plan=_one_profile(name="planned"), start="batch", connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        dialog_closed = lambda: not _shows(app, "#text")  # noqa: E731
        await pilot.press("a")
        await _until(pilot, lambda: _shows(app, "#text"), what="the add-profile dialog")
        app.screen.query_one("#text").value = "sawtooth teeth=3 height_mm=0.6 double"
        await pilot.press("enter")
        await _until(pilot, lambda: dialog_closed() and [p.label for p in app.plan.profiles] == ["A", "B"],
                     what="profile B added")
        await pilot.press("e")
        await _until(pilot, lambda: _shows(app, "#text"), what="the cuts-and-cycles dialog")
        app.screen.query_one("#text").value = "2 x 4"
        await pilot.press("enter")
        await _until(pilot, lambda: dialog_closed() and (app.plan.cuts, app.plan.cycles) == (2, 4),
                     what="2 cuts x 4 cycles")
        await _until(pilot, lambda: "2 cuts, 4 cycles" in str(app.screen.query_one("#plan-title").render()),
                     what="the plan title")
        await pilot.press("s")
        await _until(pilot, lambda: _shows(app, "#text"), what="the save dialog")
        app.screen.query_one("#text").value = str(tmp_path / "week.toml")
        await pilot.press("enter")
        await _until(pilot, lambda: (tmp_path / "week.toml").exists(), what="the plan saved")
    saved = load_plan(tmp_path / "week.toml")
    assert saved.profiles[1].left.generator == "sawtooth" and saved.profiles[1].symmetric
    assert (saved.cuts, saved.cycles) == (2, 4)


def test_characterize_a_side_spring(tmp_path, quick_pilot):
    asyncio.run(_test_characterize_a_side_spring(tmp_path))


async def _test_characterize_a_side_spring(tmp_path):
    app = _app(tmp_path / "runs", plan=_one_profile(), start="springs")
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        screen = app.screen
        for n in (1, 2, 3):
            await pilot.press("r")
            await _until(pilot, lambda: len(screen.fits) == n, timeout_s=60, what=f"sample {n}")
        summary = str(screen.query_one("#spring-summary").render())
        assert "paper 0.57" in summary
        assert screen.query_one("#spring-table").row_count == 3
    factors = [f.factor for f in screen.fits]
    assert all(0.5 < f < 0.65 for f in factors), factors  # true factors drawn around 0.57
    assert len(list((tmp_path / "runs" / "springs-side-T1.2").glob("*.h5"))) == 3


def test_o_keeps_one_profile(tmp_path, quick_pilot):
    asyncio.run(_test_o_keeps_one_profile(tmp_path))


async def _test_o_keeps_one_profile(tmp_path):
    bench = Bench(tmp_path / "runs", port_lister=lambda: [])
    app = StationApp(bench, plan=demo_plan(name="seven"), start="batch", connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        assert "o keeps profile A alone" in str(app.screen.query_one("#prompt").render())
        await pilot.press("o")
        await _until(pilot, lambda: [p.label for p in app.plan.profiles] == ["A"], what="profile A alone")
        assert len(app.plan.steps()) == 3


def test_the_navigation_bar_is_clickable(tmp_path):
    asyncio.run(_test_the_navigation_bar_is_clickable(tmp_path))


async def _test_the_navigation_bar_is_clickable(tmp_path):
    bench = Bench(tmp_path / "runs", port_lister=lambda: [])
    app = StationApp(bench, plan=demo_plan(), start="batch", connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.click("NavBar", offset=(30, 0))  # " 4 Runs"
        await _until(pilot, lambda: type(app.screen).__name__ == "RunsScreen", what="the Runs screen")
        await pilot.press("2")
        await _until(pilot, lambda: type(app.screen).__name__ == "BatchScreen", what="the Batch screen")


def test_x_stops_a_recording_early_and_keeps_it(tmp_path, quick_pilot):
    asyncio.run(_test_x_stops_a_recording_early_and_keeps_it(tmp_path))


async def _test_x_stops_a_recording_early_and_keeps_it(tmp_path):
    runs = tmp_path / "runs"
    app = _app(runs, plan=_one_profile(cycles=20, name="early"))
    async with app.run_test(size=(80, 24)) as pilot:
        await _until(pilot, lambda: app.bench.connected, what="the rig to connect")
        await pilot.press("enter")
        await _until(pilot, lambda: _recording_samples(app) > 20, what="a recording under way")
        await pilot.press("x")
        await _until(pilot, lambda: _reviewing(app), what="the review")
        await _until(pilot, lambda: any("stopped early" in m for m in _messages(app)),
                     what="the notification")
    (path,) = (runs / "early").glob("*.h5")
    run = load_run(path)
    assert run.status == "aborted" and "operator" in run.meta["status_reason"]
    assert len(run.data) > 20
