"""`station firmware install` onto a temporary fake CIRCUITPY folder."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from station.cli import main
from station.firmware_install import DRIVE_BYTES, board_modules, plan_install


@pytest.fixture
def drive(tmp_path) -> Path:
    root = tmp_path / "CIRCUITPY"
    root.mkdir()
    (root / "boot_out.txt").write_text("Adafruit CircuitPython 9.2.1 on 2024-11-20; Adafruit Trinket M0 with samd21e18\n")
    return root


@pytest.mark.parametrize("order", ["path-first", "option-first"])
def test_dry_run_lists_files_and_sizes_and_copies_nothing(drive, capsys, order):
    argv = [str(drive), "--dry-run"] if order == "path-first" else ["--dry-run", str(drive)]
    assert main(["firmware", "install", *argv]) == 0
    out = capsys.readouterr().out
    plan = plan_install()
    lines = {line.split()[0]: line.split()[1:] for line in out.splitlines()[1:] if line.startswith("  ")}
    for item in plan.files:  # each file with its size and the clusters it takes on the drive
        assert lines[item.dest] == [f"{item.size_bytes:,}", "B", f"{item.on_drive_bytes:,}", "B"]
    assert f"{plan.on_drive_bytes:,} B of the" in out  # the drive use of the whole firmware
    assert "lib/" not in out  # register-level ADS1115: no driver library on the board
    assert "__init__.py" not in out and "install" not in out.replace("firmware install", "")
    assert "dry run" in out
    assert sorted(p.name for p in drive.iterdir()) == ["boot_out.txt"]


def test_install_copies_the_exact_files_and_fits_the_drive(drive, capsys):
    assert main(["firmware", "install", str(drive)]) == 0
    plan = plan_install()
    for item in plan.files:
        assert (drive / item.dest).read_bytes() == item.source.read_bytes()
    copied = sum(p.stat().st_size for p in drive.rglob("*.py"))
    assert copied == plan.total_bytes < DRIVE_BYTES
    assert not (drive / "install.py").exists() and not (drive / "__init__.py").exists()
    # a second install finds everything up to date
    assert main(["firmware", "install", str(drive)]) == 0
    assert "installed 0 file(s)" in capsys.readouterr().out


def test_only_what_the_firmware_imports_is_copied(tmp_path):
    """The plan follows the imports of boot.py and code.py: a module nothing imports, or one
    imported only by such a module, stays behind; one code.py imports through another goes."""
    firmware = tmp_path / "firmware"
    firmware.mkdir()
    (firmware / "boot.py").write_text("import usb_cdc\n")
    (firmware / "code.py").write_text("import board\nimport a\nfrom b import x\n")
    (firmware / "a.py").write_text("import c\n")
    (firmware / "b.py").write_text("x = 1\n")
    (firmware / "c.py").write_text("import a\n")  # circular: fine
    (firmware / "unused.py").write_text("import d\n")
    (firmware / "d.py").write_text("")
    assert board_modules(firmware) == ["a", "b", "c"]
    assert [f.dest for f in plan_install(firmware).files] == ["boot.py", "a.py", "b.py", "c.py", "code.py"]


def test_the_real_plan_is_the_firmware_folder_minus_the_package_file():
    from station.firmware_install import FIRMWARE_DIR

    on_board = sorted(f.dest for f in plan_install().files)
    assert on_board == sorted(p.name for p in FIRMWARE_DIR.glob("*.py") if p.name != "__init__.py")
    assert plan_install().files[-1].dest == "code.py"  # last: writing it restarts the board


def test_installed_firmware_runs_in_the_virtual_rig(drive):
    """What lands on the drive is the firmware the virtual rig runs, and it runs from there."""
    from station.acquire.client import RigClient
    from station.acquire.transport import open_transport
    from station.sim.rig import VirtualRig

    assert main(["firmware", "install", str(drive)]) == 0
    rig = VirtualRig(firmware_dir=drive)
    rig.start()
    try:
        with RigClient(open_transport(rig.path)) as client:
            assert client.identify().firmware == "station-rig"
    finally:
        rig.stop()


def test_a_folder_without_boot_out_is_refused_unless_forced(tmp_path):
    result = subprocess.run([sys.executable, "-m", "station", "firmware", "install", str(tmp_path), "--dry-run"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "boot_out.txt" in result.stderr
    assert main(["firmware", "install", str(tmp_path), "--force", "--dry-run"]) == 0


def test_a_missing_folder_is_a_one_line_error(tmp_path, capsys):
    assert main(["firmware", "install", str(tmp_path / "nope")]) == 2
    assert "is not a folder" in capsys.readouterr().err


def test_without_boot_py_the_data_port_stays_silent_and_the_console_says_why(drive):
    from station.acquire.client import RigClient
    from station.acquire.transport import open_transport
    from station.errors import RigTimeoutError
    from station.sim.rig import VirtualRig

    assert main(["firmware", "install", str(drive)]) == 0
    (drive / "boot.py").unlink()
    rig = VirtualRig(firmware_dir=drive)
    rig.start()
    try:
        client = RigClient(open_transport(rig.path), reply_timeout_s=0.3, retries=0)
        with pytest.raises(RigTimeoutError, match="no answer to identify"):
            client.identify()
        client.close()
        assert any("copy boot.py" in line for line in rig.console)
    finally:
        rig.stop()


def test_a_rig_speaking_another_protocol_version_is_refused(drive):
    from station.acquire.client import RigClient
    from station.acquire.transport import open_transport
    from station.errors import ProtocolError
    from station.sim.rig import VirtualRig

    assert main(["firmware", "install", str(drive)]) == 0
    proto = drive / "protocol.py"
    proto.write_text(proto.read_text().replace("PROTOCOL_VERSION = 1", "PROTOCOL_VERSION = 2"))
    rig = VirtualRig(firmware_dir=drive)
    rig.start()
    try:
        with RigClient(open_transport(rig.path)) as client:
            with pytest.raises(ProtocolError, match="protocol version 2.*speaks 1: update the station"):
                client.identify()
    finally:
        rig.stop()


def test_a_drive_without_room_is_refused_before_anything_is_copied(tmp_path, capsys):
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    drive = tmp_path / "CIRCUITPY"
    drive.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(drive)]).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        (drive / "boot_out.txt").write_text("Adafruit CircuitPython 9.2.1\n")
        assert main(["firmware", "install", str(drive)]) == 2
        err = capsys.readouterr().err
        assert "not enough room" in err and err.count("\n") == 1
        assert sorted(p.name for p in drive.iterdir()) == ["boot_out.txt"]  # nothing half-copied
    finally:
        subprocess.run(["umount", "-l", str(drive)])
