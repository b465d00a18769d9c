"""kill -9 of ``station acquire`` at 20 random moments: every file opens, holds every sample
received up to 0.5 s before the kill, and ``station recover`` marks it incomplete.

"Received" is measured from outside the process: ``station acquire`` prints, every 0.1 s,
how many samples it has handed to the run writer; the test timestamps each line when it
reads it (never earlier than it was written). The last count read at least 0.5 s before the
kill must be in the file. Four runs at a time, each on its own virtual rig, keep the test
around half a minute on two cores.
"""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fake_rig import SineBench, station_command

from station.sim.rig import VirtualRig
from station.storage import list_runs, load_run

KILLS = 20
PARALLEL = 4
_COUNT = re.compile(r"running (\d+) samples")


@dataclass
class Victim:
    proc: subprocess.Popen
    runs_dir: Path
    lines: list[tuple[float, int]] = field(default_factory=list)
    text: list[str] = field(default_factory=list)
    first_progress: threading.Event = field(default_factory=threading.Event)
    killed_at: float = 0.0

    def follow(self) -> None:
        for line in self.proc.stderr:  # type: ignore[union-attr]
            now = time.monotonic()
            self.text.append(line)
            match = _COUNT.search(line)
            if match:
                self.lines.append((now, int(match.group(1))))
                self.first_progress.set()

    def received_before(self, t: float) -> int:
        counts = [n for when, n in self.lines if when <= t]
        return max(counts, default=0)


def start_victim(rig: VirtualRig, runs_dir: Path) -> Victim:
    argv = station_command("acquire", "--port", rig.path, "--sample", "kill", "--runs-dir",
                           str(runs_dir), "--rate", "250",
                           "--progress-every", "0.1")
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    victim = Victim(proc, runs_dir)
    threading.Thread(target=victim.follow, daemon=True).start()
    return victim


def test_kill9_at_random_moments_then_recover(tmp_path):
    rnd = random.Random(int(os.environ.get("STATION_KILL_SEED", "9")))
    victims: list[Victim] = []
    for round_ in range(KILLS // PARALLEL):
        rigs = [VirtualRig(SineBench(freq_hz=1.0), seed=round_ * PARALLEL + k) for k in range(PARALLEL)]
        for rig in rigs:
            rig.start()
        batch = [start_victim(rig, tmp_path / f"r{round_}-{k}") for k, rig in enumerate(rigs)]
        for victim in batch:
            assert victim.first_progress.wait(30), f"station acquire never recorded: {victim.text[-3:]}"
        delays = sorted((rnd.uniform(0.05, 2.5), i) for i in range(PARALLEL))
        t0 = time.monotonic()
        for delay, i in delays:
            time.sleep(max(0.0, t0 + delay - time.monotonic()))
            batch[i].killed_at = time.monotonic()
            os.kill(batch[i].proc.pid, signal.SIGKILL)
        for victim in batch:
            victim.proc.wait(10)
            assert victim.proc.returncode == -signal.SIGKILL
        for rig in rigs:
            rig.stop()
        victims += batch

    before = {}
    for victim in victims:
        files = sorted(victim.runs_dir.rglob("*.h5"))
        assert len(files) == 1, f"expected one run file in {victim.runs_dir}"
        run = load_run(files[0])  # opens although its writer was killed
        must_have = victim.received_before(victim.killed_at - 0.5)
        assert len(run.data) >= must_have, (
            f"{files[0].name}: {len(run.data)} samples stored, {must_have} received 0.5 s before the kill")
        assert np.all(np.diff(run.data["seq"]) >= 1)
        assert run.meta["status"] == "incomplete" and run.meta["open_for_write"]
        before[files[0]] = len(run.data)

    done = subprocess.run(station_command("recover", str(tmp_path)), capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("recovered") == KILLS
    for info in list_runs(tmp_path):
        run = load_run(info.path)
        assert run.meta["status"] == "incomplete" and not run.meta["open_for_write"]
        assert "stopped before closing" in run.meta["status_reason"]
        assert len(run.data) == before[info.path]
    again = subprocess.run(station_command("recover", str(tmp_path)), capture_output=True, text=True, timeout=60)
    assert "nothing to recover" in again.stdout
