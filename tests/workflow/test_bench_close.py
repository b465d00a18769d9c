"""One owner for the rig connection: closing the bench waits for the recording's and the
monitor's threads before it touches the client (the real firmware on the virtual rig)."""

from __future__ import annotations

import threading
import time

from station.storage.reader import load_run
from station.workflow.bench import Bench
from station.workflow.demo import demo_plan
from station.workflow.virtual import HEADLESS_PACE, VirtualBench

#: far longer than the test may take: closing must not wait it out
RECONNECT_TIMEOUT_S = 120.0


def _wait_for(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")
        time.sleep(0.05)


def _alive(name: str) -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == name and t.is_alive()]


def _bench(tmp_path, faults=None) -> Bench:
    virtual = VirtualBench(seed=2, time_scale=3.0, pace=HEADLESS_PACE, faults=faults)
    return Bench(tmp_path / "runs", virtual=virtual, port_lister=lambda: [],
                 reconnect_timeout_s=RECONNECT_TIMEOUT_S)


def test_close_while_a_recording_is_reconnecting_stops_it_and_keeps_the_data(tmp_path, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(tmp_path / "station.toml"))
    plan = demo_plan(cuts=1, cycles=50, name="closing")
    spec = plan.profiles[0]
    bench = _bench(tmp_path, faults="down_s=600")  # unplugged for good
    bench.connect()
    results: list = []
    recorder = threading.Thread(target=lambda: results.append(bench.record_run(
        batch="closing", sample="s", cut=1, cycles=50, stop=threading.Event(),
        mechanism=spec.build(plan.base_dir))), name="test-recorder")
    try:
        bench.mount(plan, spec, 1)
        bench.tare()
        recorder.start()
        _wait_for(lambda: bench.recording_state()[0] == "running" and bench.trace().samples > 20,
                  60, "a recording under way")
        bench.virtual.rig.unplug()
        _wait_for(lambda: bench.recording_state()[0] == "reconnecting", 60, "the recording to reconnect")
        t0 = time.monotonic()
    finally:
        bench.close()
    closed_after_s = time.monotonic() - t0
    # close returned after the recording had ended: nobody else is inside the client
    assert _alive("acquisition") == [] and _alive("bench-monitor") == []
    assert closed_after_s < RECONNECT_TIMEOUT_S / 2, "close waited out the reconnect"
    recorder.join(timeout=60)
    assert not recorder.is_alive(), "record_run did not return"
    (result,) = results
    assert result.status == "aborted" and "closed" in result.reason
    run = load_run(result.path)
    assert run.status == "aborted" and len(run.data) == result.samples > 20
    assert "disconnect" in set(run.events["kind"])
    assert not bench.connected


def test_close_while_the_monitor_runs_joins_it(tmp_path, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(tmp_path / "station.toml"))
    bench = _bench(tmp_path)
    try:
        bench.connect()
        _wait_for(lambda: bench.readout().rate_sps > 0, 60, "the monitor to read the rig")
        assert len(_alive("bench-monitor")) == 1
    finally:
        bench.close()
    assert _alive("bench-monitor") == [] and _alive("acquisition") == []
    assert not bench.connected and bench.readout().connected is False
