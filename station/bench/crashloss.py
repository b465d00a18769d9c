"""Samples lost to ``kill -9`` of ``station acquire``: delivered by the virtual rig (its
ledger) minus stored in the run file, at random moments.

    python -m station.bench crashloss [--kills 20] [--rate 860] [--seed 9]

Each kill: a fresh virtual rig (its ledger records every frame it writes to the pty), a real
``station acquire`` process recording from it, SIGKILL after a random 0.3-3 s of recording.
The ledger's count at the moment of the kill says what was delivered; the loss is every
delivered frame from the run's first stored sample on whose seq is not in the file (frames
still unread in the pty at the kill count as lost: the process never got them).
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path


def _one(rig_seed: int, delay_s: float, rate: int, runs_dir: Path) -> tuple[int, int, float]:
    """(samples delivered from the first stored one up to the kill, of them stored, the
    recording's sample rate in SPS as stored: the virtual rig may run below its nominal rate)."""
    from station.sim.faults import Ledger
    from station.sim.rig import VirtualRig
    from station.storage import load_run

    ledger = Ledger(record_frames=True)
    rig = VirtualRig(ledger=ledger, seed=rig_seed)
    rig.start()
    try:
        argv = [sys.executable, "-m", "station", "acquire", "--port", rig.path, "--sample", "crash",
                "--runs-dir", str(runs_dir), "--rate", str(rate), "--progress-every", "0.1"]
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                env={**os.environ, "PYTHONUNBUFFERED": "1"})
        started = threading.Event()

        def follow() -> None:
            for line in proc.stderr:  # type: ignore[union-attr]
                if "samples" in line:
                    started.set()

        threading.Thread(target=follow, daemon=True).start()
        if not started.wait(60):
            proc.kill()
            raise SystemExit("station acquire did not start recording within 60 s")
        time.sleep(delay_s)
        os.kill(proc.pid, signal.SIGKILL)
        n_at_kill = ledger.sent
        proc.wait(30)
    finally:
        rig.stop()
    files = sorted(runs_dir.rglob("*.h5"))
    run = load_run(files[0])
    stored = set(run.data["seq"].tolist())
    first = min(stored)
    delivered = [f["seq"] for f in ledger.frames[:n_at_kill]
                 if f["fate"] == "delivered" and f["seq"] >= first]
    t = run.data["time_s"].to_numpy()
    sps = (len(t) - 1) / (t[-1] - t[0]) if len(t) > 1 and t[-1] > t[0] else float(rate)
    return len(delivered), len(set(delivered) & stored), sps


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m station.bench crashloss")
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--rate", type=int, default=860, help="ADC rate (SPS)")
    parser.add_argument("--seed", type=int, default=9, help="seed of the kill moments")
    args = parser.parse_args(argv)
    rnd = random.Random(args.seed)
    lost, ms = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.kills):
            delay = rnd.uniform(0.3, 3.0)
            delivered, stored, sps = _one(k, delay, args.rate, Path(tmp) / f"k{k}")
            lost.append(delivered - stored)
            ms.append(1000 * lost[-1] / sps)
            print(f"kill {k + 1:2}: after {delay:.2f} s, delivered {delivered}, stored {stored}, "
                  f"lost {lost[-1]} ({ms[-1]:.1f} ms at the {sps:.0f} SPS stored)", flush=True)
    print(f"samples lost to kill -9 (--rate {args.rate}) over {args.kills} kills: "
          f"median {statistics.median(lost):.0f} ({statistics.median(ms):.0f} ms), "
          f"max {max(lost)} ({max(ms):.0f} ms), mean {statistics.mean(lost):.1f} ({statistics.mean(ms):.1f} ms)")
    return 0
