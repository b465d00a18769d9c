"""The wire fault layer: spec parsing, and the real firmware + client under each fault."""

from __future__ import annotations

import time

import pytest

from station.acquire.client import RigClient
from station.acquire.protocol import BootNotice, ErrorNotice, SequenceTracker
from station.acquire.transport import open_transport
from station.errors import DeviceError, DisconnectedError, NotAStationRigError, UsageError
from station.sim.ads1115 import volts_to_code
from station.sim.faults import FaultPlan

from fake_rig import ConstantBench, SineBench, check_against_ledger


def test_spec_parsing():
    plan = FaultPlan.parse("drop=0.01, corrupt=0.02,garbage=0.001,reset_at=5s+500ms,stall_s=0.1,no_adc")
    assert plan.drop == 0.01 and plan.corrupt == 0.02 and plan.garbage == 0.001
    assert plan.reset_at == (0.5, 5.0) and plan.stall_s == 0.1 and plan.no_adc
    assert FaultPlan.parse(plan.to_spec()) == plan
    assert not FaultPlan.parse("").any


@pytest.mark.parametrize(
    "spec,message",
    [
        ("drop=2", "between 0 and 1"),
        ("dorp=0.1", "unknown fault 'dorp'"),
        ("reset_at=soon", "not a time"),
        ("foreign=modem", "foreign"),
        ("drop", "needs a value"),
    ],
)
def test_bad_specs_are_one_line_usage_errors(spec, message):
    with pytest.raises(UsageError, match=message):
        FaultPlan.parse(spec)


def stream(client: RigClient, n: int, timeout_s: float = 15.0, on_disconnect=None):
    """Stream n samples with the client; returns (samples list, tracker, messages)."""
    tracker = SequenceTracker()
    rows: list[tuple] = []
    messages = []
    client.start()
    deadline = time.monotonic() + timeout_s
    while len(rows) < n:
        assert time.monotonic() < deadline, f"only {len(rows)} of {n} samples"
        try:
            block = client.read(0.2)
        except DisconnectedError:
            assert on_disconnect is not None, "unexpected disconnect"
            on_disconnect()
            continue
        messages += block.messages
        resets = [m.at_sample for m in block.messages if isinstance(m, BootNotice)]
        tracker.update(block.samples, resets)
        rows += block.samples.tolist()
    sent = client.stop()
    tail = client.read(0.05)
    tracker.update(tail.samples)
    rows += tail.samples.tolist()
    tracker.finish(sent)
    return rows, tracker, messages


def as_array(rows):
    import numpy as np

    from station.acquire.protocol import SAMPLE_DTYPE

    return np.array(rows, dtype=SAMPLE_DTYPE)


def test_drop_corrupt_garbage_never_accepted_and_missing_exact(rig_factory):
    rig = rig_factory(SineBench(), faults="drop=0.02,corrupt=0.02,garbage=0.01", seed=11)
    with RigClient(open_transport(rig.path)) as client:
        rows, tracker, _ = stream(client, 1500)
        corrupt = client.stats.corrupt
    ledger = rig.stop().to_json_dict()
    check = check_against_ledger(as_array(rows), ledger)
    assert check.unmatched == () and check.not_delivered == ()
    assert ledger["injected"]["drop"] > 0 and ledger["injected"]["corrupt"] > 0
    assert corrupt > 0
    assert tracker.stats.missing == check.lost_on_wire
    assert tracker.stats.received == len(rows) == check.sent - check.lost_on_wire


def test_reset_mid_stream_restarts_sequence_and_stream_resumes(rig_factory):
    rig = rig_factory(ConstantBench(), faults="reset_at=1.5s", time_scale=2.0)
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        rows, tracker, messages = stream(client, 2500)
        assert client.restarts == 1
    ledger = rig.stop().to_json_dict()
    assert ledger["injected"]["reset"] == 1 and ledger["boots"] == 2
    assert tracker.stats.resets == 1
    # the reset's notice, and the power-on one unless it came before the port was opened
    # (then pyserial flushed it): which one happens depends on the machine's load
    assert sum(isinstance(m, BootNotice) for m in messages) in (1, 2)
    assert check_against_ledger(as_array(rows), ledger).unmatched == ()
    seqs = [r[0] for r in rows]
    assert seqs.count(0) == 2  # the sequence started again after the reset


def test_disconnect_and_reappearance_at_the_same_path(rig_factory):
    rig = rig_factory(ConstantBench(), faults="disconnect_at=1.2s,down_s=0.5")
    client = RigClient(open_transport(rig.path))
    reconnects = []

    def reconnect():
        reconnects.append(client.reconnect(timeout_s=5))

    try:
        client.identify()
        rows, tracker, _ = stream(client, 800, on_disconnect=reconnect)
    finally:
        client.close()
    assert len(reconnects) == 1 and reconnects[0].firmware == "station-rig"
    ledger = rig.stop().to_json_dict()
    assert ledger["injected"]["disconnect"] == 1 and ledger["boots"] == 2
    assert check_against_ledger(as_array(rows), ledger).unmatched == ()


@pytest.mark.parametrize("kind,hint", [("repl", "console"), ("gps", "GPGGA")])
def test_a_foreign_device_is_refused_with_a_clear_message(rig_factory, kind, hint):
    rig = rig_factory(faults=f"foreign={kind}")
    time.sleep(0.1)
    client = RigClient(open_transport(rig.path), reply_timeout_s=1.2, retries=0)
    with pytest.raises(NotAStationRigError, match="not a station rig") as info:
        client.identify()
    client.close()
    assert hint in str(info.value)
    assert "\n" not in str(info.value)


def test_i2c_errors_become_error_frames_and_counters(rig_factory):
    rig = rig_factory(ConstantBench(), faults="i2c=0.02", seed=3)
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        rows, tracker, messages = stream(client, 600)
        status = client.status()
    assert status.i2c_errors > 0
    assert any(isinstance(m, ErrorNotice) and m.code == "i2c" for m in messages)
    assert tracker.stats.missing == 0  # a failed read sends no frame; the sequence has no hole


def test_saturation_becomes_an_error_frame(rig_factory):
    rig = rig_factory(ConstantBench(), faults="saturate_at=0.5s,saturate_s=0.3")
    with RigClient(open_transport(rig.path)) as client:
        rows, _, messages = stream(client, 500)
        status = client.status()
    clamped = volts_to_code(5.3, 6.144)  # the input diodes hold the pin at VDD + 0.3 V
    assert clamped in [r[2] for r in rows]
    assert any(isinstance(m, ErrorNotice) and m.code == "saturated" for m in messages)
    assert status.sat_events == 1


def test_no_adc_is_reported_and_start_refused(rig_factory):
    rig = rig_factory(faults="no_adc=1")
    with RigClient(open_transport(rig.path)) as client:
        identity = client.identify()
        assert identity.adc == "missing"
        with pytest.raises(DeviceError, match="ADS1115 not found"):
            client.start()


def test_stall_shows_as_a_jump_in_device_time(rig_factory):
    rig = rig_factory(ConstantBench(), faults="stall_at=0.6s,stall_s=0.4")
    with RigClient(open_transport(rig.path)) as client:
        rows, tracker, _ = stream(client, 500)
    ticks = [r[1] for r in rows]
    assert max((b - a) % 2**29 for a, b in zip(ticks, ticks[1:])) >= 390
    assert tracker.stats.missing == 0


def test_a_repl_already_echoing_is_named_as_a_console(rig_factory):
    rig = rig_factory(faults="foreign=repl")
    for attempt in range(2):  # the first key enters the REPL; from then on it echoes
        client = RigClient(open_transport(rig.path), reply_timeout_s=0.6, retries=0)
        with pytest.raises(NotAStationRigError) as info:
            client.identify()
        client.close()
        assert "console" in str(info.value), (attempt, str(info.value))
