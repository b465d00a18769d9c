"""Host-only: copy the rig firmware onto a CIRCUITPY drive (``station firmware install``).

The files are those the board runs: ``boot.py`` and ``code.py`` from ``station/firmware/``
and every module of that folder they import, found by reading their imports
(:func:`board_modules`), so nothing the firmware does not import is copied. The firmware
talks to the ADS1115 at register level: no library goes under ``lib/`` (the Trinket M0's
~17.8 KB heap has no room for ``adafruit_ads1x15``). ``code.py`` is written last:
CircuitPython restarts when it changes, and by then everything it imports is in place.
"""

from __future__ import annotations

import ast
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from station.errors import FirmwareInstallError

FIRMWARE_DIR = Path(__file__).resolve().parent / "firmware"
ENTRY_FILES = ("boot.py", "code.py")  # what CircuitPython runs; code.py is copied last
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


def _imports(path: Path) -> list[str]:
    """Top-level module names a firmware file imports, in the order it imports them."""
    names: list[str] = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [alias.name.split(".")[0] for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module.split(".")[0])
    return names


def board_modules(firmware_dir: Path = FIRMWARE_DIR) -> list[str]:
    """The firmware's own modules (files of ``firmware_dir``) that boot.py and code.py import,
    directly or through each other, e.g. ``["protocol", "rig", ...]``; built-in modules of
    the board (``board``, ``busio``...) are not files there and are left out."""
    found: list[str] = []
    pending = [firmware_dir / name for name in ENTRY_FILES]
    while pending:
        for name in _imports(pending.pop(0)):
            source = firmware_dir / f"{name}.py"
            if name not in found and source.is_file():
                found.append(name)
                pending.append(source)
    return found


def plan_install(firmware_dir: Path = FIRMWARE_DIR) -> InstallPlan:
    """The files to copy: boot.py, the modules the firmware imports, then code.py."""
    names = [ENTRY_FILES[0], *(f"{m}.py" for m in board_modules(firmware_dir)), ENTRY_FILES[1]]
    files = []
    for name in names:
        src = Path(firmware_dir) / name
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


#: libraries that earlier versions of the firmware installed under lib/ (no longer used)
OLD_LIBRARIES = ("adafruit_ads1x15", "adafruit_bus_device")


def leftover_files(target: Path) -> list[str]:
    """What an earlier install left that this firmware does not use: ``.mpy`` copies of its
    own modules (with a ``.py`` and an ``.mpy`` of a module on the drive, which one is
    imported is up to CircuitPython's import order) and the old driver libraries under
    ``lib/`` (they only take drive space now). The technician is told to delete them."""
    found = []
    for item in plan_install().files:
        mpy = target / (item.dest[:-3] + ".mpy")
        if mpy.exists():
            found.append(str(mpy.relative_to(target)))
    for package in OLD_LIBRARIES:
        for path in (target / "lib" / package, target / "lib" / (package + ".mpy")):
            if path.exists():
                found.append(str(path.relative_to(target)))
    return found
