"""A run can be read by another process while it is being written (SWMR), every time."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from station.storage import load_run

WRITER = """
import sys, time
sys.path.insert(0, {helpers!r})
from storage_rows import rows
from station.storage import RunWriter
w = RunWriter.create({folder!r}, sample="live", flush_interval_s=0.05)
print(w.path, flush=True)
n, t0 = 0, time.monotonic()
while time.monotonic() - t0 < 2.0:
    w.append(rows(n, 200)); n += 200
    w.add_event("tick", str(n)); w.update_wire({{"frames": n}})
    time.sleep(0.002)
w.close("ok")
"""


def test_reader_sees_a_growing_consistent_run_while_it_is_written(tmp_path):
    code = WRITER.format(helpers=os.path.dirname(__file__), folder=str(tmp_path))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    path = proc.stdout.readline().strip()
    lengths = []
    while proc.poll() is None:
        run = load_run(path)
        assert np.array_equal(run.data["seq"], np.arange(len(run.data)))
        lengths.append(len(run.data))
    assert proc.returncode == 0
    assert len(lengths) >= 3 and lengths == sorted(lengths) and lengths[-1] > lengths[0]
    final = load_run(path)
    assert final.meta["status"] == "ok" and len(final.data) >= lengths[-1]
