"""Host-only: copy the rig firmware and its libraries onto a CIRCUITPY drive.

Never copied to the board. The files are ``boot.py``, ``code.py`` and ``protocol.py`` at the
drive's root, and the Adafruit ADS1x15 and BusDevice libraries under ``lib/``, taken from
the PyPI packages installed with the station (so the firmware always runs with the driver
version the tests ran against). ``code.py`` is written last: CircuitPython restarts when it
changes, and by then everything it imports is in place.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from station.errors import FirmwareInstallError

FIRMWARE_DIR = Path(__file__).resolve().parent
BOARD_FILES = ("boot.py", "protocol.py", "code.py")  # code.py last (it triggers a reload)
#: package -> the modules the firmware needs from it
LIBRARIES = {
    "adafruit_bus_device": ("__init__.py", "i2c_device.py"),
    "adafruit_ads1x15": ("__init__.py", "ads1x15.py", "ads1115.py", "ads1015.py", "analog_in.py"),
}
DRIVE_BYTES = 64 * 1024  # the Trinket M0's CIRCUITPY drive
#: FAT overhead of a fresh 64 KB CIRCUITPY (boot sector, FAT, root directory) and the files
#: CircuitPython itself keeps there (boot_out.txt, settings.toml...); an estimate.
RESERVED_BYTES = 8 * 1024
CLUSTER_BYTES = 512


@dataclass(frozen=True)
class FileCopy:
    source: Path
    dest: str  # relative to the drive, with "/" separators
    size_bytes: int

    @property
    def on_drive_bytes(self) -> int:
        return -(-self.size_bytes // CLUSTER_BYTES) * CLUSTER_BYTES


@dataclass(frozen=True)
class InstallPlan:
    files: tuple[FileCopy, ...]

    @property
    def total_bytes(self) -> int:
        return sum(f.size_bytes for f in self.files)

    @property
    def on_drive_bytes(self) -> int:
        return sum(f.on_drive_bytes for f in self.files)

    @property
    def fits(self) -> bool:
        return self.on_drive_bytes <= DRIVE_BYTES - RESERVED_BYTES


def _package_dir(name: str) -> Path:
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise FirmwareInstallError(
            f"the Python package {name} is not installed; pip install adafruit-circuitpython-"
            f"{'ads1x15' if 'ads' in name else 'busdevice'}"
        )
    return Path(list(spec.submodule_search_locations)[0])


def plan_install() -> InstallPlan:
    """The files to copy, from this station's firmware folder and installed libraries."""
    files: list[FileCopy] = []
    for package, modules in LIBRARIES.items():
        root = _package_dir(package)
        for module in modules:
            src = root / module
            if not src.exists():
                raise FirmwareInstallError(f"{src} is missing from the installed {package}")
            files.append(FileCopy(src, f"lib/{package}/{module}", src.stat().st_size))
    for name in BOARD_FILES:
        src = FIRMWARE_DIR / name
        files.append(FileCopy(src, name, src.stat().st_size))
    return InstallPlan(tuple(files))


def _mount_points() -> list[Path]:
    points: list[Path] = []
    mounts = Path("/proc/mounts")
    if mounts.exists():
        for line in mounts.read_text().splitlines():
            parts = line.split()
            if len(parts) >= 2:
                points.append(Path(parts[1].replace("\\040", " ")))
    user = os.environ.get("USER", "")
    for base in (Path("/media") / user, Path("/run/media") / user, Path("/media"), Path("/Volumes")):
        candidate = base / "CIRCUITPY"
        points.append(candidate)
    if sys.platform == "win32":  # pragma: no cover - drive letters
        points += [Path(f"{letter}:/") for letter in "DEFGHIJKLMNOPQRSTUVWXYZ"]
    return points


def find_circuitpy_drives() -> list[Path]:
    """Mounted CircuitPython drives (named CIRCUITPY, holding boot_out.txt)."""
    found: list[Path] = []
    for point in _mount_points():
        try:
            named = point.name == "CIRCUITPY" or (sys.platform == "win32" and (point / "boot_out.txt").exists())
            if named and point.is_dir() and point.resolve() not in [f.resolve() for f in found]:
                found.append(point)
        except OSError:
            continue
    return found


def resolve_target(path: str | None, *, force: bool) -> Path:
    """The drive to install to: the given folder (checked), or the one CIRCUITPY found."""
    if path is None:
        drives = find_circuitpy_drives()
        if not drives:
            raise FirmwareInstallError(
                "no CIRCUITPY drive found: plug in the Trinket M0 running CircuitPython "
                "(TRINKETBOOT is its bootloader: copy the CircuitPython UF2 there first), "
                "or give the drive's folder"
            )
        if len(drives) > 1:
            raise FirmwareInstallError(
                "more than one CIRCUITPY drive: give one of " + ", ".join(map(str, drives))
            )
        target = drives[0]
    else:
        target = Path(path)
    if not target.is_dir():
        raise FirmwareInstallError(f"{target} is not a folder")
    if not (target / "boot_out.txt").exists() and not force:
        raise FirmwareInstallError(
            f"{target} has no boot_out.txt, so it is not a CircuitPython drive; "
            "use --force to install there anyway"
        )
    return target


def install(plan: InstallPlan, target: Path) -> list[str]:
    """Copy the plan's files; returns the destinations written (unchanged files skipped).

    Checks first that the drive has room for the files that change (a drive that fills up
    half-way would keep a truncated library), and removes a file it could not finish."""
    changes = [item for item in plan.files if not _up_to_date(target / item.dest, item.source)]
    needed = sum(item.on_drive_bytes for item in changes)
    freed = sum(-(-(target / item.dest).stat().st_size // CLUSTER_BYTES) * CLUSTER_BYTES
                for item in changes if (target / item.dest).is_file())
    try:
        free = shutil.disk_usage(target).free
    except OSError:
        free = None
    if free is not None and needed - freed > free:
        raise FirmwareInstallError(
            f"not enough room on {target}: the firmware needs {needed - freed:,} B more, "
            f"{free:,} B are free; delete files you do not need (old lib/ bundles) and retry"
        )
    written: list[str] = []
    for item in changes:
        dest = target / item.dest
        try:
            dest.parent.mkdir(parents=True, exist_ok=True)
            with open(dest, "wb") as fh:
                fh.write(item.source.read_bytes())
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            try:
                dest.unlink()  # never leave a truncated module for CircuitPython to import
            except OSError:
                pass
            raise FirmwareInstallError(f"cannot write {dest}: {exc.strerror or exc}") from exc
        written.append(item.dest)
    return written


def _up_to_date(dest: Path, source: Path) -> bool:
    """True when the drive already holds this exact file (spare the flash)."""
    try:
        return dest.is_file() and dest.read_bytes() == source.read_bytes()
    except OSError:
        return False


def shadowing_files(target: Path) -> list[str]:
    """Bundle .mpy copies of our libraries already on the drive: with both a .py and an .mpy
    of a module on the drive, which one is imported is up to CircuitPython's import order,
    so the technician is told to remove the old ones."""
    found = []
    for package, modules in LIBRARIES.items():
        for module in modules:
            mpy = target / "lib" / package / (module[:-3] + ".mpy")
            if mpy.exists():
                found.append(str(mpy.relative_to(target)))
    for package in LIBRARIES:
        mpy = target / "lib" / (package + ".mpy")
        if mpy.exists():
            found.append(str(mpy.relative_to(target)))
    return found
