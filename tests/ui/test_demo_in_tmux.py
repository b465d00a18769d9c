"""`station demo` in a real terminal (tmux): it draws the Batch screen, records a cut from
the keyboard, and quits cleanly."""

import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

TMUX = shutil.which("tmux") or "/usr/bin/tmux"
pytestmark = pytest.mark.skipif(not Path(TMUX).exists(), reason="tmux is not installed")


def _capture(session: str) -> str:
    out = subprocess.run([TMUX, "capture-pane", "-p", "-t", session], capture_output=True, text=True)
    return out.stdout


def _wait_for(session: str, text: str, timeout_s: float) -> str:
    deadline = time.monotonic() + timeout_s
    screen = ""
    while time.monotonic() < deadline:
        screen = _capture(session)
        if text in screen:
            return screen
        time.sleep(0.3)
    raise AssertionError(f"{text!r} never appeared; the screen was:\n{screen}")


def test_station_demo_draws_and_quits(tmp_path):
    session = f"station-{uuid.uuid4().hex[:8]}"
    station = Path(sys.executable).with_name("station")
    command = f"{station} demo --profiles A --cycles 2 --runs-dir {tmp_path / 'runs'}; echo EXIT=$?; sleep 120"
    env = dict(os.environ, STATION_CONFIG=str(tmp_path / "station.toml"), TERM="xterm-256color")
    subprocess.run(
        [TMUX, "new-session", "-d", "-s", session, "-x", "80", "-y", "24", command],
        check=True, env=env, cwd=tmp_path,
    )
    try:
        screen = _wait_for(session, "Mount profile A", 120)
        assert "1 Rig" in screen and "2 Batch" in screen
        _wait_for(session, "Rig: virtual rig", 60)
        subprocess.run([TMUX, "send-keys", "-t", session, "Enter"], check=True)
        _wait_for(session, "retakes", 120)  # the review prompt after the recording
        screen = _wait_for(session, "Accept", 30)  # the footer follows within a frame
        assert "samples" in screen
        subprocess.run([TMUX, "send-keys", "-t", session, "q"], check=True)
        screen = _wait_for(session, "EXIT=", 60)
        assert "EXIT=0" in screen
        assert "Traceback" not in screen
    finally:
        subprocess.run([TMUX, "kill-session", "-t", session], capture_output=True)
    (run,) = (tmp_path / "runs").glob("demo-*/A-bumps_cut1_*.h5")
    assert run.stat().st_size > 0
