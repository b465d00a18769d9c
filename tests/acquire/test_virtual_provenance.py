"""A run recorded on the virtual rig says so: seed and truth in the run, firmware identity kept."""

from __future__ import annotations

from pathlib import Path

from station.acquire.acquisition import AcquisitionSettings, start_run
from station.acquire.calibration import Calibration
from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.sim.physics import make_source
from station.storage import load_run
from station.storage.provenance import (
    firmware_label,
    rig_label,
    virtual_note_path,
    virtual_rig_of,
)


def test_a_virtual_run_stores_its_seed_and_truth_and_the_firmware_identity(rig_factory, tmp_path):
    source = make_source("side-spring", seed=5, cut=2)
    rig = rig_factory(source, seed=7, time_scale=2.0)
    note_path = virtual_note_path(rig.path)
    assert note_path.exists()
    client = RigClient(open_transport(rig.path))
    try:
        identity = client.identify()
        acq = start_run(client, tmp_path, sample="s", rig="side-spring", calibration=Calibration(),
                        settings=AcquisitionSettings(duration_s=0.5), durable=False)
        result = acq.wait(timeout=30)
        assert result is not None, "the acquisition did not end within 30 s"
    finally:
        client.close()
    rig.stop()
    assert not note_path.exists()
    run = load_run(result.path)
    note = virtual_rig_of(run.meta)
    assert note is not None and note["seed"] == 7
    assert note["truth"] == source.truth()
    assert rig_label(run.meta).startswith("virtual rig, seed 7")
    fw = run.meta["firmware"]
    assert fw["firmware"] == identity.firmware and fw["firmware_version"] == identity.firmware_version
    label = firmware_label(fw)
    assert label.startswith(f"{identity.firmware} {identity.firmware_version}")
    assert identity.board in label


def test_a_physical_rig_has_no_note(tmp_path):
    port = tmp_path / "ttyACM0"
    assert virtual_rig_of({"source": f"rig:{port}", "extra": {}}) is None
    assert rig_label({"source": f"rig:{port}", "extra": {}}) == "physical rig"
    assert rig_label({"source": "import:imada:x.csv"}).startswith("imported")
    assert not Path(str(port) + ".virtual.json").exists()
