"""station recover: killed writers are finalized, live ones left alone, half-created files removed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
from storage_rows import rows

from station.storage import RunWriter, list_runs, load_run, recover

WRITER = """
import sys, time
sys.path.insert(0, {helpers!r})
from storage_rows import rows
from station.storage import RunWriter
w = RunWriter.create({folder!r}, sample="victim", batch="b", flush_interval_s=0.05)
print(w.path, flush=True)
n = 0
while True:
    w.append(rows(n, 50)); n += 50
    w.update_wire({{"frames": n, "corrupt": 1}})
    time.sleep(0.005)
"""


def test_killed_writer_is_recovered_with_its_data(tmp_path):
    helpers = os.path.dirname(__file__)
    proc = subprocess.Popen([sys.executable, "-c", WRITER.format(helpers=helpers, folder=str(tmp_path))],
                            stdout=subprocess.PIPE, text=True)
    path = proc.stdout.readline().strip()
    time.sleep(0.8)
    assert [r.action for r in recover(tmp_path)] == ["in-use"]  # alive: left alone
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = load_run(path)
    assert before.meta["open_for_write"] and len(before.data) > 0
    results = recover(tmp_path)
    assert [r.action for r in results] == ["recovered"]
    after = load_run(path)
    assert not after.meta["open_for_write"] and after.meta["status"] == "incomplete"
    assert np.array_equal(after.data["seq"], before.data["seq"])
    assert after.meta["wire"]["corrupt"] == 1 and after.meta["end_time"]
    assert recover(tmp_path) == []


def test_live_writer_in_this_process_is_left_alone(tmp_path):
    w = RunWriter.create(tmp_path, sample="live")
    w.append(rows(0, 10))
    w.flush()
    assert all(r.action != "recovered" for r in recover(tmp_path))
    w.append(rows(10, 10))
    assert list_runs(tmp_path)[0].status == "incomplete"  # readable while being written
    w.close("ok")
    assert recover(tmp_path) == [] and load_run(w.path).meta["status"] == "ok"
    assert np.array_equal(load_run(w.path).data["seq"], np.arange(20))


def test_half_created_part_file_is_removed(tmp_path):
    part = tmp_path / "b" / ".s_cut1_20260101T000000Z.123.h5.part"
    part.parent.mkdir()
    with h5py.File(part, "w") as h5:
        h5.attrs["schema"] = "station-run"
    results = recover(tmp_path)
    assert [r.action for r in results] == ["removed"] and not part.exists()


def test_damaged_files_are_reported_and_left_untouched(tmp_path):
    w = RunWriter.create(tmp_path, sample="cut")
    w.append(rows(0, 5000))
    w.close("ok")
    damaged = w.path.read_bytes()[:-700]
    w.path.write_bytes(damaged)
    (tmp_path / "notes.h5").write_text("not hdf5")
    results = recover(tmp_path)
    assert sorted(r.action for r in results) == ["unreadable", "unreadable"]
    assert w.path.read_bytes() == damaged
