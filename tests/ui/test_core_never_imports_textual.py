"""The UI-free core: importing any core package must not pull in Textual (or the UI)."""

import json
import subprocess
import sys

import pytest

CORE = [
    "station.acquire",
    "station.model",
    "station.reports",
    "station.storage",
    "station.sim",
    "station.firmware",
    "station.workflow",
]


#: firmware files that are programs for the board, not modules the host imports
FIRMWARE_PROGRAMS = {"boot", "code"}
#: the one firmware module the host imports too (as station.firmware.protocol); the board's
#: other modules import CircuitPython's (supervisor, board) and each other by top-level name
HOST_FIRMWARE = {"protocol"}


def _board_only() -> set[str]:
    from station.firmware_install import board_modules

    return FIRMWARE_PROGRAMS | (set(board_modules()) - HOST_FIRMWARE)


def _submodules(package: str) -> list[str]:
    """The package and every module in it (found on disk: a module that fails to import is
    still listed, and then fails the test)."""
    import importlib
    import pkgutil

    pkg = importlib.import_module(package)  # an unimportable core package fails here
    names = [package]
    for info in pkgutil.walk_packages(getattr(pkg, "__path__", []), prefix=package + ".",
                                      onerror=lambda name: names.append(name)):
        if package == "station.firmware" and info.name.rsplit(".", 1)[-1] in _board_only():
            continue  # the board's programs and modules: they import CircuitPython's
        if info.name.startswith("station.sim.hostmods."):
            continue  # CircuitPython stand-ins executed per virtual board, never imported
        names.append(info.name)
    return names


@pytest.mark.parametrize("package", CORE)
def test_core_package_does_not_import_textual(package):
    modules = _submodules(package)
    code = (
        "import importlib, json, sys\n"
        f"mods = {modules!r}\n"
        "failed = []\n"
        "for m in mods:\n"
        "    try:\n"
        "        importlib.import_module(m)\n"
        "    except BaseException as exc:\n"
        "        failed.append([m, repr(exc)])\n"
        "bad = sorted(k for k in sys.modules if k == 'textual' or k.startswith('textual.')"
        " or k.startswith('station.ui'))\n"
        "print(json.dumps([bad, failed]))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    bad, failed = json.loads(out.stdout.strip().splitlines()[-1])
    assert failed == [], f"{package}: modules that do not import (so not checked): {failed}"
    assert len(modules) > 1 or package == "station.firmware", modules
    assert bad == [], f"{package} imports {bad}"
