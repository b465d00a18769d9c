"""Host versions of the CircuitPython modules the rig firmware imports.

Each file here stands in for one built-in module of CircuitPython on the Trinket M0. They
are not imported the usual way: :func:`load_modules` executes every file into a fresh module
object bound to one emulated board (``_machine``), so several virtual rigs can run in one
process, each with its own ``board``, ``usb_cdc`` and clock. :func:`run_firmware` runs a
firmware file with an ``__import__`` that serves these modules (and the firmware's own
``protocol``) to it; everything else (``struct``, ``adafruit_ads1x15``...) is the real module.
"""

from __future__ import annotations

import builtins
import types
from pathlib import Path
from typing import Any, Callable

HERE = Path(__file__).resolve().parent
FIRMWARE_DIR = HERE.parent.parent / "firmware"

#: the modules provided here, in load order (board needs busio)
HOST_MODULES = ("micropython", "gc", "time", "supervisor", "busio", "digitalio", "board", "usb_cdc")

#: firmware modules that live next to code.py on the CIRCUITPY drive
FIRMWARE_MODULES = ("protocol",)


def load_modules(machine: Any, firmware_dir: Path = FIRMWARE_DIR) -> dict[str, types.ModuleType]:
    """Fresh host modules bound to ``machine`` (see station.sim.rig.Machine), and the
    firmware's own modules loaded from ``firmware_dir`` as the board would."""
    modules: dict[str, types.ModuleType] = {}
    for name in HOST_MODULES:
        path = HERE / f"{name}.py"
        module = types.ModuleType(name)
        module.__file__ = str(path)
        module._machine = machine  # type: ignore[attr-defined]
        module._modules = modules  # type: ignore[attr-defined]
        exec(compile(path.read_text(), str(path), "exec"), module.__dict__)
        modules[name] = module
    for name in FIRMWARE_MODULES:
        path = Path(firmware_dir) / f"{name}.py"
        module = types.ModuleType(name)
        module.__file__ = str(path)
        exec(compile(path.read_text(), str(path), "exec"), module.__dict__)
        modules[name] = module
    return modules


def run_firmware(
    path: Path, modules: dict[str, types.ModuleType], print_fn: Callable[..., None]
) -> dict[str, Any]:
    """Execute one firmware file (boot.py, code.py) as CircuitPython would; returns its globals."""
    real_import = builtins.__import__

    def firmware_import(name, globals=None, locals=None, fromlist=(), level=0):
        if level == 0 and name in modules:
            return modules[name]
        return real_import(name, globals, locals, fromlist, level)

    firmware_builtins = dict(vars(builtins))
    firmware_builtins["__import__"] = firmware_import
    firmware_builtins["print"] = print_fn
    namespace: dict[str, Any] = {
        "__name__": "__main__",
        "__file__": str(path),
        "__builtins__": firmware_builtins,
    }
    exec(compile(Path(path).read_text(), str(path), "exec"), namespace)
    return namespace
