"""A rig that goes mute while the port stays open (a hung link): the run does not wait
forever. A short stall is ridden out and recorded; a rig that stays mute fails the run with
its data and a reason."""

from __future__ import annotations

import time

from fake_rig import SineBench

from station.acquire.acquisition import AcquisitionSettings, start_run
from station.acquire.calibration import Calibration
from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.storage import load_run


def record(rig, runs_dir, stall_after_samples=None, **settings):
    """Record a run; with ``stall_after_samples``, the rig stalls (the fault plan's
    ``stall_s``) once the run holds that many samples, not at a guessed rig time."""
    client = RigClient(open_transport(rig.path), reply_timeout_s=0.3)
    try:
        client.identify()
        acq = start_run(client, runs_dir, sample="s", calibration=Calibration(),
                        settings=AcquisitionSettings(**settings), durable=False)
        if stall_after_samples is not None:
            deadline = time.monotonic() + 30
            while acq.snapshot().n_samples <= stall_after_samples:
                assert time.monotonic() < deadline, f"timed out waiting for {stall_after_samples} samples"
                time.sleep(0.05)
            rig.faults.schedule("stall", rig.now_s())
        result = acq.wait(timeout=60)
        assert result is not None, "the acquisition did not end"
    finally:
        client.close()
    return result, load_run(result.path)


def test_a_short_stall_is_ridden_out_and_recorded(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="stall_s=1.5")
    result, run = record(rig, tmp_path, stall_after_samples=50, duration_s=3.0, silence_timeout_s=0.5,
                         reconnect_timeout_s=5)
    assert result.status == "ok", result.reason
    assert "stall" in run.events["kind"].tolist()
    assert run.data["time_s"].iloc[-1] >= 3.0


def test_a_rig_that_stays_mute_fails_the_run_with_its_data(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="stall_s=20")
    result, run = record(rig, tmp_path, stall_after_samples=50, duration_s=10.0, silence_timeout_s=0.5,
                         reconnect_timeout_s=1.0)
    assert result.status == "failed" and "stopped answering" in result.reason
    assert run.meta["status"] == "failed" and len(run.data) == result.n_samples > 50
    assert "stall" in run.events["kind"].tolist()


def test_a_link_that_loses_every_frame_fails_the_run(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="drop=1")
    result, run = record(rig, tmp_path, duration_s=5.0, silence_timeout_s=0.4, reconnect_timeout_s=1.0)
    assert result.status == "failed" and "loses every frame" in result.reason
    assert run.meta["wire"]["missing"] > 100  # counted from the rig's stop reply
