"""`station demo --headless`: the demo batch end to end in a real process, report path last.

A subset (one profile, two cuts, one cycle) keeps the test short; the full batch is timed by
``python -m station.bench demo``.
"""

import os
import subprocess
import sys

import h5py


def test_headless_demo_writes_runs_and_a_report(tmp_path):
    out = tmp_path / "out"
    env = dict(os.environ, STATION_CONFIG=str(tmp_path / "station.toml"))
    proc = subprocess.run(
        [sys.executable, "-m", "station", "demo", "--headless", "--out", str(out),
         "--profiles", "C", "--cuts", "2", "--cycles", "1"],
        capture_output=True, text=True, timeout=120, env=env,
    )
    assert proc.returncode == 0, proc.stderr
    report = proc.stdout.strip().splitlines()[-1]
    assert report.endswith("report.html")
    html = open(report, encoding="utf-8").read()
    assert "C-detents" in html
    runs = sorted((out / "runs" / "demo").glob("*.h5"))
    assert len(runs) == 2
    for path in runs:
        with h5py.File(path, "r") as h5:
            entry = h5["entry"]
            assert entry.attrs["status"] == "ok"
            assert entry.attrs["batch"] == "demo"
            assert len(entry["data"]["force"]) > 50
    assert "Traceback" not in proc.stderr


def test_headless_demo_needs_an_output_folder(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "station", "demo", "--headless"],
        capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "--out" in proc.stderr
