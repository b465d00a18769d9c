"""A run recovered after kill -9 states how many complete cycles it holds (it said 0)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import numpy as np

from station.acquire.segment import segment
from station.storage import load_run, recover
from station.storage.recovery import count_cycles

WRITER = """
import sys, time
import numpy as np
sys.path.insert(0, {helpers!r})
from storage_rows import rows
from station.acquire.segment import segment
from station.storage import RunWriter
block = rows(0, 1400)  # a triangle stroke of 200 samples: 7 presses and 7 releases
block["direction"], block["stroke"], _ = segment(block["time_s"], block["disp_mm"])
w = RunWriter.create({folder!r}, sample="victim", batch="b", flush_interval_s=0.05)
from station.errors import StorageError
try:
    w.append(block)
    w.flush()
except StorageError:
    pass  # "disk full": every row is written all the same
print(w.path, flush=True)
time.sleep(60)
"""


def _motion(n: int = 4000, rate_sps: float = 500.0):
    t = np.arange(n) / rate_sps
    d = np.clip(4 * np.sin(2 * np.pi * 0.4 * t), 0, None)  # presses and releases, rests between
    return t, d


def test_count_cycles_follows_the_segmenter():
    t, d = _motion()
    direction, stroke, cycles = segment(t, d)
    assert cycles >= 2
    assert count_cycles(stroke, direction) == cycles
    for cut in (300, 1000, 2345):  # a run cut short anywhere
        assert count_cycles(stroke[:cut], direction[:cut]) == segment(t[:cut], d[:cut])[2]


def test_recovered_run_counts_its_cycles(tmp_path):
    helpers = os.path.dirname(__file__)
    proc = subprocess.Popen([sys.executable, "-c", WRITER.format(helpers=helpers, folder=str(tmp_path))],
                            stdout=subprocess.PIPE, text=True)
    path = proc.stdout.readline().strip()
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert [r.action for r in recover(tmp_path)] == ["recovered"]
    run = load_run(path)
    expected = segment(run.data["time_s"].to_numpy(), run.data["disp_mm"].to_numpy())[2]
    assert expected >= 5 and run.meta["cycles"] == expected


FILLER = """
import sys, time
import numpy as np
sys.path.insert(0, {helpers!r})
from storage_rows import rows
from station.storage import RunWriter
rng = np.random.default_rng(1)
w = RunWriter.create({folder!r}, sample="big", batch="b", flush_interval_s=0.05, min_free_bytes=0)
block = rows(0, 17000)  # uncompressed while live: ~0.75 MB of the 1 MiB disk
for name in ("force_n", "disp_mm", "time_s"):
    block[name] = rng.normal(size=len(block))  # incompressible
from station.errors import StorageError
try:
    w.append(block)
    w.flush()
except StorageError:
    pass  # "disk full": every row is written all the same
print(w.path, flush=True)
time.sleep(60)
"""


def test_recover_on_a_full_disk_fails_cleanly_and_keeps_the_original(small_disk):
    helpers = os.path.dirname(__file__)
    proc = subprocess.Popen([sys.executable, "-c", FILLER.format(helpers=helpers, folder=str(small_disk))],
                            stdout=subprocess.PIPE, text=True)
    path = proc.stdout.readline().strip()
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert path, "the writer did not get its file on the small disk"
    before = open(path, "rb").read()
    # In a process of its own, as `station recover` runs: HDF5 meets ENOSPC here, and a library
    # that has failed a write on a full disk may crash a later close in the same process
    # (h5py#914; seen as a segfault of a later test in the same pytest worker).
    code = ("import json, sys; from station.storage import recover; "
            "print(json.dumps([r.action for r in recover(sys.argv[1])]))")
    out = subprocess.run([sys.executable, "-c", code, str(small_disk)], capture_output=True,
                         text=True, timeout=120)
    # (the process itself may still die at exit in HDF5's clean-up after ENOSPC: a known
    # weakness of recover on a full disk; what it reported and left on disk is checked here)
    assert out.stdout.strip(), out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1]) == ["failed"]
    assert open(path, "rb").read() == before  # the original is untouched
    leftovers = [p.name for p in small_disk.rglob("*") if p.is_file() and p.name != os.path.basename(path)]
    assert leftovers == []  # no half-written copy left to fill the disk
    assert len(load_run(path).data) == 17000
