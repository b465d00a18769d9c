"""``station acquire`` end to end: a ``station sim`` process, a real pty, a real run file."""

from __future__ import annotations

import subprocess

import h5py
import numpy as np
import pytest
from fake_rig import station_command

from station.storage import load_run


def acquire(*args, timeout=60):
    return subprocess.run(station_command("acquire", *args), capture_output=True, text=True, timeout=timeout)


def test_sim_plus_acquire_gives_the_documented_layout(sim_factory, tmp_path):
    sim = sim_factory("--speed", "20", rig="side-spring", seed=2)
    done = acquire("--port", sim.path, "--sample", "S-1", "--cut", "2", "--batch", "springs",
                   "--spring", "side:1.2", "--cycles", "1", "--tare", "--runs-dir", str(tmp_path / "runs"))
    assert done.returncode == 0, done.stderr
    path = done.stdout.strip().splitlines()[-1]
    assert path.endswith(".h5") and "/springs/S-1_cut2_" in path
    with h5py.File(path) as h5:
        assert h5.attrs["schema"] == "station-run" and int(h5.attrs["schema_version"]) == 1
        entry = h5["entry"]
        for key in ("sample", "cut", "batch", "operator", "start_time", "end_time", "status",
                    "status_reason", "firmware", "calibration", "station_version"):
            assert key in entry.attrs, key
        data = entry["data"]
        assert data.attrs["signal"] == "force" and data.attrs["axes"] == "displacement"
        for name in ("force", "displacement", "time", "seq", "raw_force", "raw_displacement",
                     "stroke", "direction", "contact"):
            assert data[name].shape[0] > 0
        assert data["force"].attrs["units"] == "N" and data["raw_force"].attrs["units"] == "counts"
        assert "frames" in str(dict(entry.attrs))  # wire_frames etc.
    run = load_run(path)
    assert run.meta["status"] == "ok" and run.meta["rig"] == "side-spring"
    assert run.spring == {"kind": "side", "thickness_mm": 1.2}
    seq = run.data["seq"].to_numpy()
    assert seq[0] == 0 and np.all(np.diff(seq) == 1), "seq is not contiguous on a clean wire"
    assert run.meta["wire"]["missing"] == 0 and run.meta["calibration"]["tare_n"] != 0
    assert "samples" in done.stderr  # the progress line


def test_unwritable_runs_folder_is_one_line_error(sim_factory, unwritable):
    sim = sim_factory(rig="side-spring")
    done = acquire("--port", sim.path, "--sample", "x", "--duration", "1",
                   "--runs-dir", str(unwritable))
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "Traceback" not in done.stderr
    assert "writable" in done.stderr or "cannot create" in done.stderr


@pytest.mark.parametrize("args,message", [
    (["--sample", "x", "--cycles", "0"], "--cycles"),
    (["--sample", "x", "--rate", "300"], "--rate"),
    (["--sample", "x", "--spring", "middle:3"], "--spring"),
    (["--sample", "x", "--cycles", "2", "--duration", "3"], "not allowed with"),
    (["--sample", "x", "--port", "/dev/no-such-port"], "/dev/no-such-port"),
])
def test_bad_input_is_one_line_exit_2(args, message):
    done = acquire(*args, timeout=30)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and done.stderr.strip().count("\n") == 0


@pytest.fixture
def unwritable(tmp_path):
    import os

    target = tmp_path / "ro"
    target.mkdir()
    if os.geteuid() == 0:
        if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(target)]).returncode:
            pytest.skip("cannot mount a read-only tmpfs")
        yield target
        subprocess.run(["umount", "-l", str(target)])
    else:
        target.chmod(0o555)
        yield target
        target.chmod(0o755)


def test_sim_with_faults_every_delivered_sample_in_the_run(sim_factory, tmp_path):
    sim = sim_factory("--speed", "20", rig="side-spring", seed=4, faults="drop=0.01,corrupt=0.01,garbage=0.005")
    done = acquire("--port", sim.path, "--sample", "f", "--duration", "2", "--runs-dir", str(tmp_path))
    assert done.returncode == 0, done.stderr
    ledger = sim.stop()
    run = load_run(done.stdout.strip().splitlines()[-1])
    cols = ["seq", "raw_force", "raw_displacement", "raw_supply", "contact"]
    stored = [tuple(int(v) for v in r) for r in run.data[cols].itertuples(index=False)]
    delivered = [(f["seq"], f["a0"], f["a1"], f["a2"], f["contact"]) for f in ledger["frames"]
                 if f["fate"] == "delivered"]
    assert sorted(stored) == sorted(delivered) and len(set(stored)) == len(stored)
    lost = sum(1 for f in ledger["frames"] if f["fate"] != "delivered")
    assert run.meta["wire"]["missing"] == lost > 0
    assert run.meta["wire"]["corrupt"] > 0


def test_spring_specs():
    from station.cli.acquire import parse_spring
    from station.errors import UsageError

    assert parse_spring("side:1.2") == {"kind": "side", "thickness_mm": 1.2}
    assert parse_spring("base:20x1.4") == {"kind": "base", "width_mm": 20.0, "thickness_mm": 1.4}
    for bad in ("side", "side:-1", "base:20", "base:ax1", "top:1"):
        with pytest.raises(UsageError):
            parse_spring(bad)
