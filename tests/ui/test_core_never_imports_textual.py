"""The UI-free core: importing any core package must not pull in Textual (or the UI)."""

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


def _submodules(package: str) -> list[str]:
    import importlib
    import pkgutil

    try:
        pkg = importlib.import_module(package)
    except ImportError:
        return [package]
    names = [package]
    for info in pkgutil.walk_packages(getattr(pkg, "__path__", []), prefix=package + "."):
        if package == "station.firmware" and info.name.rsplit(".", 1)[-1] in FIRMWARE_PROGRAMS:
            continue  # the board's programs: importing one on the host would run it
        names.append(info.name)
    return names


@pytest.mark.parametrize("package", CORE)
def test_core_package_does_not_import_textual(package):
    modules = _submodules(package)
    code = (
        "import importlib, sys\n"
        f"mods = {modules!r}\n"
        "failed = []\n"
        "for m in mods:\n"
        "    try:\n"
        "        importlib.import_module(m)\n"
        "    except Exception as exc:\n"
        "        failed.append((m, repr(exc)))\n"
        "bad = sorted(k for k in sys.modules if k == 'textual' or k.startswith('textual.')"
        " or k.startswith('station.ui'))\n"
        "print(repr((bad[:5], failed[:3])))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    bad, _failed = eval(out.stdout.strip())  # noqa: S307 - our own repr
    assert bad == [], f"{package} imports {bad}"
