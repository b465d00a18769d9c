"""``station acquire`` onto real, small tmpfs mounts that fill up during the run.

Every sample the virtual rig delivered (its ledger) must be in the file, the run must end
``failed`` with a "disk full" reason and a ``stop`` event, the summary line must count what
the file holds, the file must open and ``station recover`` must call it closed. A ballast
file leaves each mount a little more than the station's stop threshold free, so the disk
fills within a second or two of recording. Mounts are always unmounted (fixture teardown).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import pytest
from fake_rig import station_command

from station.storage import load_run
from station.storage.writer import RESERVE_BYTES

#: (tmpfs size, --min-free-mb, bytes left free above the stop threshold by the ballast)
CASES = [
    ("512k", "0", 40_000),
    ("1m", "0.05", 60_000),
    ("2m", "0.5", 80_000),
    ("4m", "1", 100_000),
]


@pytest.fixture
def tmpfs(tmp_path):
    mounted: list[str] = []

    def mount(size: str):
        if os.geteuid() != 0:
            pytest.skip("needs root to mount a tmpfs")
        target = tmp_path / f"disk-{size}"
        target.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(target)],
                              capture_output=True, text=True)
        assert done.returncode == 0, f"mount failed: {done.stderr}"
        mounted.append(str(target))
        return target

    try:
        yield mount
    finally:
        for target in mounted:
            subprocess.run(["umount", "-l", target], check=False)


@pytest.mark.parametrize(("size", "min_free_mb", "headroom"), CASES)
def test_a_full_disk_keeps_every_received_sample(sim_factory, tmpfs, size, min_free_mb, headroom):
    disk = tmpfs(size)
    stop_below = int(float(min_free_mb) * 1e6) + RESERVE_BYTES
    ballast = shutil.disk_usage(disk).free - stop_below - headroom - 64 * 1024
    if ballast > 0:
        (disk / "ballast").write_bytes(b"\0" * ballast)
    sim = sim_factory(rig="side-spring", seed=7)
    done = subprocess.run(
        station_command("acquire", "--port", sim.path, "--sample", "full", "--runs-dir", str(disk),
                        "--min-free-mb", min_free_mb, "--duration", "120"),
        capture_output=True, text=True, timeout=180)
    ledger = sim.stop()
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr and "Segmentation" not in done.stderr
    summary = re.search(r"^failed: storage: disk full.*; (\d+) samples", done.stderr, re.M)
    assert summary, done.stderr
    run = load_run(done.stdout.strip().splitlines()[-1])
    assert run.meta["status"] == "failed" and "disk full" in run.meta["status_reason"]
    assert list(run.events["kind"])[-1] == "stop"
    assert not run.meta["open_for_write"]
    cols = ["seq", "raw_force", "raw_displacement", "raw_supply", "contact"]
    stored = sorted(tuple(int(v) for v in r) for r in run.data[cols].itertuples(index=False))
    delivered = sorted((f["seq"], f["a0"], f["a1"], f["a2"], f["contact"]) for f in ledger["frames"]
                       if f["fate"] == "delivered")
    assert len(stored) == len(delivered) == int(summary.group(1)) > 100
    assert stored == delivered
    print(f"{size} tmpfs, --min-free-mb {min_free_mb}: {len(stored)} delivered, {len(stored)} stored, "
          f"{run.meta['status']}: {run.meta['status_reason']}")
    again = subprocess.run(station_command("recover", str(disk)), capture_output=True, text=True, timeout=60)
    assert again.returncode == 0 and "nothing to recover" in again.stdout, again.stdout + again.stderr
