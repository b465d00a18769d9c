"""RunWriter -> load_run round trips, naming, notes, listing, bad files."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from storage_rows import rows

from station.errors import RunFormatError, StorageError
from station.storage import RunWriter, list_runs, load_dataframe, load_run, set_run_note
from station.storage import layout
from station.storage.paths import safe_id


def test_round_trip_keeps_every_row_and_the_layout(tmp_path):
    spring = {"kind": "side", "thickness_mm": 1.2, "width_mm": None}
    with RunWriter.create(tmp_path, sample="C-1", batch="b", cut=3, operator="ana",
                          rig="side-spring", spring=spring, calibration={"force": {"range_n": 10}},
                          firmware={"name": "station-fw"}) as w:
        for k in range(5):
            w.append(rows(k * 300, 300))
        w.add_event("reconnect", "gap of 0.4 s", time_s=1.0, seq=600)
        w.update_wire({"frames": 1500, "corrupt": 3, "missing": 0})
    run = load_run(w.path)
    assert list(run.data.columns) == list(layout.COLUMN_NAMES)
    assert np.array_equal(run.data["seq"], np.arange(1500))
    assert run.meta["status"] == "ok" and run.meta["end_time"]
    assert run.meta["sample"] == "C-1" and run.meta["cut"] == 3 and run.meta["batch"] == "b"
    assert run.meta["wire"]["corrupt"] == 3 and run.meta["calibration"]["force"]["range_n"] == 10
    assert run.spring == spring and run.meta["rig"] == "side-spring"
    assert run.events["kind"].tolist() == ["reconnect"]
    with h5py.File(w.path) as h5:
        assert h5.attrs["schema"] == "station-run" and h5.attrs["schema_version"] == 1
        assert h5["entry"].attrs["NX_class"] == "NXentry"
        data = h5["entry/data"]
        assert data.attrs["signal"] == "force" and data.attrs["axes"] == "displacement"
        assert data["force"].attrs["units"] == "N" and data["displacement"].attrs["units"] == "mm"
        assert data["force"].compression == "gzip" and data["force"].chunks
        assert data.attrs["wire_corrupt"] == 3 and h5["entry"].attrs["wire_frames"] == 1500


def test_dataframe_carries_metadata(tmp_path):
    with RunWriter.create(tmp_path, sample="s") as w:
        w.append(rows(0, 10))
    df = load_dataframe(w.path)
    assert len(df) == 10 and df.attrs["sample"] == "s" and df.attrs["path"] == str(w.path)


def test_runs_are_never_overwritten(tmp_path):
    paths = []
    for _ in range(3):  # same sample, cut and (usually) the same second
        with RunWriter.create(tmp_path, sample="same", batch="b") as w:
            w.append(rows(0, 5))
        paths.append(w.path)
    assert len(set(paths)) == 3 and all(p.exists() for p in paths)


@pytest.mark.parametrize("hostile", ["../../escape", "/etc/passwd", "..", ".hidden", "a/b\\c"])
def test_sample_ids_cannot_escape_the_folder(tmp_path, hostile):
    with RunWriter.create(tmp_path / "runs", sample=hostile, batch=hostile) as w:
        w.append(rows(0, 1))
    assert w.path.resolve().is_relative_to((tmp_path / "runs").resolve())
    assert not w.path.name.startswith(".") and not w.path.parent.name.startswith(".")
    assert load_run(w.path).meta["sample"] == hostile  # the ID itself is kept as typed
    assert safe_id(hostile) == safe_id(safe_id(hostile))


def test_note_and_flag_update_keeps_data(tmp_path):
    with RunWriter.create(tmp_path, sample="s") as w:
        w.append(rows(0, 100))
    set_run_note(w.path, "edge chipped", flagged=True)
    run = load_run(w.path)
    assert run.meta["note"] == "edge chipped" and run.meta["flagged"] == 1
    assert len(run.data) == 100


def test_list_runs_recursive(tmp_path):
    for batch, sample in (("b1", "A"), ("b2", "B")):
        with RunWriter.create(tmp_path, sample=sample, batch=batch, cut=2) as w:
            w.append(rows(0, 7))
    (tmp_path / "junk.h5").write_bytes(b"not hdf5")
    infos = list_runs(tmp_path)
    good = [i for i in infos if i.status == "ok"]
    assert sorted((i.batch, i.sample, i.cut, i.n_samples) for i in good) == [
        ("b1", "A", 2, 7), ("b2", "B", 2, 7)]
    assert [i.status for i in infos if i.path.name == "junk.h5"] == ["unreadable"]


def test_not_a_run_file_is_refused(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as h5:
        h5["x"] = 1
    with pytest.raises(RunFormatError, match="not a station run"):
        load_run(other)
    (tmp_path / "text.h5").write_text("hello")
    with pytest.raises(RunFormatError):
        load_run(tmp_path / "text.h5")


def test_unwritable_folder_is_a_stated_reason(unwritable_dir):
    with pytest.raises(StorageError, match="not writable|cannot create|Read-only"):
        RunWriter.create(unwritable_dir / "runs", sample="s")
    with pytest.raises(StorageError, match="not writable|cannot create|Read-only"):
        RunWriter.create(unwritable_dir, sample="s", batch="")


def test_full_disk_stops_with_reason_and_keeps_flushed_data(small_disk):
    w = RunWriter.create(small_disk, sample="s", min_free_bytes=256 * 1024)
    n, error = 0, None
    noise = np.random.default_rng(0)
    try:
        while n < 10_000_000:
            block = rows(n, 2000)
            block["force_n"] = noise.normal(size=2000)  # incompressible
            w.append(block)
            w.flush()
            n += 2000
    except StorageError as exc:
        error = exc
    w.close("failed", str(error))
    assert error is not None and "disk full" in str(error)
    run = load_run(w.path)
    assert run.meta["status"] == "failed" and "disk full" in run.meta["status_reason"]
    assert np.array_equal(run.data["seq"], np.arange(len(run.data))) and len(run.data) >= n - 2000
