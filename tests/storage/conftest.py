"""Fixtures for the storage tests: real HDF5 files in temp folders, real mounts when root."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest


@pytest.fixture(autouse=True)
def _station_config(tmp_path, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(tmp_path / "station.toml"))


def _mount(target: Path, options: str) -> bool:
    if os.geteuid() != 0:
        return False
    target.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(target)],
                          capture_output=True)
    return done.returncode == 0


@pytest.fixture
def unwritable_dir(tmp_path):
    """A folder the station cannot write: a read-only tmpfs as root, chmod 0o555 otherwise."""
    target = tmp_path / "ro"
    if _mount(target, "ro,size=64k"):
        yield target
        subprocess.run(["umount", "-l", str(target)], check=False)
    else:
        target.mkdir()
        target.chmod(0o555)
        if os.access(target, os.W_OK):
            pytest.skip("cannot make an unwritable folder here")
        yield target
        target.chmod(0o755)


@pytest.fixture
def small_disk(tmp_path):
    """A real 1 MiB file system (tmpfs), so writes hit ENOSPC for real."""
    target = tmp_path / "small"
    if not _mount(target, "size=1m"):
        pytest.skip("cannot mount a small tmpfs (needs root)")
    yield target
    subprocess.run(["umount", "-l", str(target)], check=False)
