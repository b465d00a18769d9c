"""A batch killed mid-run (kill -9) resumes where it stopped and loses nothing stored."""

import os
import signal
import subprocess
import sys
import threading
import time

from station.storage.reader import load_run


def _demo(out, env):
    return [sys.executable, "-m", "station", "demo", "--headless", "--out", str(out),
            "--profiles", "A", "--cuts", "3", "--cycles", "2"]


def _wait_for(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")
        time.sleep(0.05)


def test_killed_batch_resumes(tmp_path):
    out = tmp_path / "out"
    batch = out / "runs" / "demo"
    env = dict(os.environ, STATION_CONFIG=str(tmp_path / "station.toml"))
    proc = subprocess.Popen(_demo(out, env), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    lines: list[str] = []  # progress lines: "[ 1/3] A (bumps) cut 1: ...", read as they come
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    try:
        _wait_for(lambda: any(line.startswith("[ 1/3]") for line in lines) or proc.poll() is not None,
                  120, "cut 1 to be recorded")
        assert proc.poll() is None, f"the demo ended before the kill: {''.join(lines)}"
        # the run file of cut 2 exists once its recording has started
        _wait_for(lambda: len(list(batch.glob("*.h5"))) >= 2 or proc.poll() is not None,
                  120, "the recording of cut 2 to start")
        assert proc.poll() is None, f"the demo ended before the kill: {''.join(lines)}"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    before = {p.name: p.stat().st_size for p in batch.glob("*.h5")}
    assert before, "the first cut was stored before the kill"

    again = subprocess.run(_demo(out, env), capture_output=True, text=True, timeout=120, env=env)
    assert again.returncode == 0, again.stderr
    assert again.stdout.strip().splitlines()[-1].endswith("report.html")
    runs = sorted(batch.glob("*.h5"))
    assert len(runs) == 3
    assert all(load_run(p).status == "ok" for p in runs)
    # what was stored before the kill is still there, untouched or set aside, never deleted
    kept = {p.name for p in runs} | {p.name for p in (batch / "interrupted").glob("*.h5")}
    assert set(before) <= kept
    cuts = sorted(int(load_run(p).meta["cut"]) for p in runs)
    for p in (batch / "interrupted").glob("*.h5"):  # the cut being recorded at the kill
        assert load_run(p).status == "incomplete"  # finalized: opens, keeps what was flushed
    assert cuts == [1, 2, 3]
