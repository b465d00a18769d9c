"""``station firmware install [PATH] [--force] [--dry-run]``: put the rig firmware on a board."""

from __future__ import annotations

import argparse

from station.errors import FirmwareInstallError


def configure(parser: argparse.ArgumentParser) -> None:
    # A sub-command, not a positional "action": with two positionals argparse consumes the
    # optional PATH too early, and `install --dry-run PATH` was refused.
    sub = parser.add_subparsers(dest="action", metavar="install", required=True)
    install = sub.add_parser("install", help="copy the firmware to a CIRCUITPY drive")
    install.add_argument("path", nargs="?", help="the CIRCUITPY drive's folder (default: find it)")
    install.add_argument("--force", action="store_true", help="install into a folder without boot_out.txt")
    install.add_argument("--dry-run", action="store_true", help="list what would be copied, copy nothing")


def run(args: argparse.Namespace) -> int:
    import shutil

    from station.firmware_install import (
        DRIVE_BYTES,
        RESERVED_BYTES,
        install,
        leftover_files,
        plan_install,
        resolve_target,
    )

    target = resolve_target(args.path, force=args.force)
    plan = plan_install()
    budget = DRIVE_BYTES - RESERVED_BYTES
    verb = "would copy" if args.dry_run else "copying"
    print(f"{verb} to {target} (file size, and the 512 B clusters it takes on the drive):")
    for item in plan.files:
        print(f"  {item.dest:<20} {item.size_bytes:>7,} B {item.on_drive_bytes:>7,} B")
    print(f"  {'total':<20} {plan.total_bytes:>7,} B {plan.on_drive_bytes:>7,} B "
          f"of the {budget:,} B a {DRIVE_BYTES // 1024} KB CIRCUITPY drive leaves for files "
          f"({100 * plan.on_drive_bytes / budget:.0f} %)")
    try:
        usage = shutil.disk_usage(target)
        print(f"  {target}: {usage.used:,} B used, {usage.free:,} B free")
    except OSError:
        pass
    if not plan.fits:
        raise FirmwareInstallError(
            f"the firmware needs {plan.on_drive_bytes:,} B on the drive but a Trinket M0 has "
            f"about {budget:,} B usable"
        )
    for path in leftover_files(target):
        print(f"  warning: {path} is left from an older install and is not used; delete it")
    if args.dry_run:
        print("dry run: nothing copied")
        return 0
    written = install(plan, target)
    unchanged = len(plan.files) - len(written)
    print(f"installed {len(written)} file(s)" + (f", {unchanged} already up to date" if unchanged else "")
          + "; press the board's reset button once so boot.py enables the data port")
    return 0
