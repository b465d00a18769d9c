"""A host killed mid-stream does not lock the rig: ``kill -9`` of ``station acquire`` leaves
the rig streaming, and the next ``station acquire`` on the same port takes it over (its
configure ends the old stream; docs/protocol.md) and records a run that ends ``ok``."""

from __future__ import annotations

import os
import signal
import subprocess
import threading

from fake_rig import SineBench, station_command

from station.sim.rig import VirtualRig
from station.storage import list_runs, load_run


def test_after_kill9_the_next_recording_on_the_same_rig_is_ok(tmp_path):
    rig = VirtualRig(SineBench(freq_hz=1.0), seed=9)
    rig.start()
    try:
        argv = station_command("acquire", "--port", rig.path, "--sample", "killed", "--runs-dir",
                               str(tmp_path / "first"), "--rate", "250", "--progress-every", "0.1")
        victim = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                  env={**os.environ, "PYTHONUNBUFFERED": "1"})
        recording = threading.Event()
        lines: list[str] = []

        def follow() -> None:
            for line in victim.stderr:  # type: ignore[union-attr]
                lines.append(line)
                if "running" in line and "samples" in line:
                    recording.set()

        threading.Thread(target=follow, daemon=True).start()
        assert recording.wait(30), f"the first station acquire never recorded: {lines[-3:]}"
        os.kill(victim.pid, signal.SIGKILL)
        assert victim.wait(10) == -signal.SIGKILL

        second = subprocess.run(
            station_command("acquire", "--port", rig.path, "--sample", "again", "--runs-dir",
                            str(tmp_path / "second"), "--rate", "250", "--duration", "1"),
            capture_output=True, text=True, timeout=60)
        assert second.returncode == 0, second.stderr
        assert "refused" not in second.stderr
        runs = list_runs(tmp_path / "second")
        assert len(runs) == 1
        run = load_run(runs[0].path)
        assert run.meta["status"] == "ok", run.meta.get("status_reason")
        assert len(run.data) > 50  # 1 s at 250 SPS, three single-shot conversions a frame
        assert run.data["seq"][0] == 0  # the new stream's samples only
    finally:
        rig.stop()
