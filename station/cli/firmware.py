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
    from station.firmware.install import (
        DRIVE_BYTES,
        RESERVED_BYTES,
        install,
        plan_install,
        resolve_target,
        shadowing_files,
    )

    target = resolve_target(args.path, force=args.force)
    plan = plan_install()
    budget = DRIVE_BYTES - RESERVED_BYTES
    verb = "would copy" if args.dry_run else "copying"
    print(f"{verb} to {target}:")
    for item in plan.files:
        print(f"  {item.dest:<36} {item.size_bytes:>7,} B")
    print(f"  {'total':<36} {plan.total_bytes:>7,} B "
          f"({plan.on_drive_bytes:,} B on the drive of {budget:,} B usable of {DRIVE_BYTES // 1024} KB)")
    if not plan.fits:
        raise FirmwareInstallError(
            f"the firmware needs {plan.on_drive_bytes:,} B on the drive but a Trinket M0 has "
            f"about {budget:,} B usable"
        )
    for path in shadowing_files(target):
        print(f"  warning: {path} is an older bundle copy of a library installed here; delete it")
    if args.dry_run:
        print("dry run: nothing copied")
        return 0
    written = install(plan, target)
    unchanged = len(plan.files) - len(written)
    print(f"installed {len(written)} file(s)" + (f", {unchanged} already up to date" if unchanged else "")
          + "; press the board's reset button once so boot.py enables the data port")
    return 0
