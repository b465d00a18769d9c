"""Acquisition against the virtual rig (real firmware, real pty): nothing lost or invented."""

from __future__ import annotations


import numpy as np
import pytest
from fake_rig import ConstantBench, SineBench

from station.acquire.acquisition import AcquisitionSettings, measure_tare, start_run
from station.acquire.calibration import Calibration
from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.errors import CalibrationError
from station.storage import load_run


def record(rig, runs_dir, **settings):
    client = RigClient(open_transport(rig.path))
    try:
        client.identify()
        acq = start_run(client, runs_dir, sample="s", calibration=Calibration(),
                        settings=AcquisitionSettings(**settings), durable=False)
        result = acq.wait(timeout=30)
        assert result is not None, "the acquisition did not end"
    finally:
        client.close()
    ledger = rig.stop().to_json_dict()
    return result, load_run(result.path), ledger


def keys(data, with_seq=True):
    cols = ["raw_force", "raw_displacement", "raw_supply", "contact"]
    if with_seq:
        cols = ["seq"] + cols
    return [tuple(int(v) for v in row) for row in data[cols].itertuples(index=False)]


def ledger_keys(ledger, fate="delivered", with_seq=True):
    out = []
    for f in ledger["frames"]:
        if f["fate"] == fate:
            k = (f["a0"], f["a1"], f["a2"], f["contact"])
            out.append(((f["seq"],) + k) if with_seq else k)
    return out


def test_faults_every_delivered_sample_stored_once_missing_exact(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="drop=0.02,corrupt=0.02,garbage=0.01", seed=5)
    result, run, ledger = record(rig, tmp_path, duration_s=2.0)
    stored = keys(run.data)
    assert len(stored) == len(set(stored)), "a sample was stored twice"
    assert sorted(stored) == sorted(ledger_keys(ledger)), "stored samples differ from those delivered"
    lost = sum(1 for f in ledger["frames"] if f["fate"] != "delivered")
    assert lost > 0 and run.meta["wire"]["missing"] == lost
    assert run.meta["wire"]["corrupt"] > 0 and ledger["injected"]["corrupt"] > 0
    assert np.all(np.diff(run.data["seq"]) >= 1)
    assert run.meta["status"] == "ok" and "duration" in run.meta["status_reason"]


def test_reset_mid_run_continues_the_same_run(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="reset_at=1.0s", time_scale=2.0)
    result, run, ledger = record(rig, tmp_path, duration_s=2.5)
    assert ledger["boots"] == 2 and run.meta["wire"]["resets"] == 1
    # every delivered frame of both boots, in the order sent (boot 1, then boot 2)
    assert keys(run.data, with_seq=False) == ledger_keys(ledger, with_seq=False)
    assert np.all(np.diff(run.data["seq"]) >= 1) and np.all(np.diff(run.data["time_s"]) >= 0)
    assert "reset" in run.events["kind"].tolist()


def test_disconnect_mid_run_reconnects_and_records_the_gap(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="disconnect_at=1.0s,down_s=0.5")
    result, run, ledger = record(rig, tmp_path, duration_s=2.5)
    assert result.status == "ok", result.reason
    assert ledger["injected"]["disconnect"] == 1
    kinds = run.events["kind"].tolist()
    assert "disconnect" in kinds and "reconnect" in kinds
    assert run.meta["wire"]["reconnects"] == 1
    # every delivered frame of both boots is stored, once, in the order sent, except the few
    # that were in the pty's buffer when the link dropped (lost with it, as on a real USB
    # unplug; the run counts them as missing): one contiguous run of them, at the disconnect
    stored, delivered = keys(run.data, with_seq=False), ledger_keys(ledger, with_seq=False)
    i = next((k for k, (a, b) in enumerate(zip(stored, delivered)) if a != b), len(stored))
    in_flight = len(delivered) - len(stored)
    assert 0 <= in_flight <= 50, (len(stored), len(delivered))
    assert stored[:i] == delivered[:i] and stored[i:] == delivered[i + in_flight:]
    gap = np.max(np.diff(run.data["time_s"]))
    assert gap >= 0.4  # the time without the rig shows in the run clock
    assert len(run.data) == len(set(keys(run.data)))


def test_cycles_stop_condition_and_segmentation(rig_factory, tmp_path):
    rig = rig_factory(SineBench(freq_hz=2.0), time_scale=2.0)
    result, run, _ = record(rig, tmp_path, cycles=2)
    assert result.status == "ok" and result.cycles == 2 and run.meta["cycles"] == 2
    d = run.data
    assert {1, -1} <= set(d["direction"].unique())
    assert d["stroke"].max() >= 4


def test_snapshot_and_display_callback_never_block_storage(rig_factory, tmp_path):
    rig = rig_factory(SineBench())
    seen = []

    def broken_display(rows):
        seen.append(len(rows))
        raise RuntimeError("the display fell over")

    client = RigClient(open_transport(rig.path))
    try:
        client.identify()
        acq = start_run(client, tmp_path, sample="s", calibration=Calibration(),
                        settings=AcquisitionSettings(duration_s=1.0), on_rows=broken_display)
        snaps = []
        while acq.wait(timeout=0.1) is None:
            snaps.append(acq.snapshot())
        result = acq.result
    finally:
        client.close()
    run = load_run(result.path)
    assert sum(seen) == len(run.data) == result.n_samples
    assert snaps and snaps[-1].n_samples > 0 and len(snaps[-1].disp_mm_history) > 0


def test_tare_from_a_quiet_window_and_refused_when_not_quiet(rig_factory):
    rig = rig_factory(ConstantBench(volts=(2.45, 2.5, 5.0, 0.0)))
    with RigClient(open_transport(rig.path)) as client:
        cal, info = measure_tare(client, Calibration(), window_s=0.3)
        assert info.offset_n == pytest.approx(4.9 * 0.05, abs=0.01)
        assert cal.tare_n == info.offset_n
    noisy = rig_factory(SineBench(amplitude_v=0.5))
    with RigClient(open_transport(noisy.path)) as client:
        with pytest.raises(CalibrationError, match="not quiet"):
            measure_tare(client, Calibration(), window_s=0.3)


def test_full_disk_stops_the_run_with_a_reason_and_keeps_the_data(rig_factory, tmp_path):
    import os
    import shutil
    import subprocess

    from station.storage.writer import RESERVE_BYTES

    disk = tmp_path / "disk"
    disk.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(disk)]).returncode:
        pytest.skip("needs root to mount a small tmpfs")
    try:
        rig = rig_factory(SineBench())
        client = RigClient(open_transport(rig.path))
        client.identify()
        # Pretend the disk is nearly full: min_free and the writer's own reserve leave ~100 kB.
        reserve = shutil.disk_usage(disk).free - 100_000 - RESERVE_BYTES
        with open(disk / "ballast", "wb") as fh:  # and make it really fill up meanwhile
            fh.write(b"\0" * 1024)
        acq = start_run(client, disk, sample="s", calibration=Calibration(), durable=False,
                        settings=AcquisitionSettings(duration_s=60), min_free_bytes=reserve)
        with open(disk / "ballast", "ab") as fh:
            for _ in range(20):
                if acq.wait(timeout=0.2) is not None:
                    break
                fh.write(b"\1" * 10_000)
                fh.flush()
        result = acq.wait(timeout=20)
        client.close()
        assert result is not None and result.status == "failed"
        assert "disk full" in result.reason
        run = load_run(result.path)
        assert run.meta["status"] == "failed" and "disk full" in run.meta["status_reason"]
        assert len(run.data) > 0 and np.all(np.diff(run.data["seq"]) == 1)
    finally:
        subprocess.run(["umount", "-l", str(disk)])


def test_rig_that_does_not_come_back_fails_the_run_with_its_data(rig_factory, tmp_path):
    rig = rig_factory(SineBench(), faults="disconnect_at=0.8s,down_s=6")
    result, run, _ = record(rig, tmp_path, duration_s=10, reconnect_timeout_s=1.0)
    assert result.status == "failed" and "did not come back" in result.reason
    assert run.meta["status"] == "failed" and len(run.data) > 50
    assert "disconnect" in run.events["kind"].tolist()
