"""Host versions of the CircuitPython modules the rig firmware imports.

Each file here stands in for one built-in module of CircuitPython on the Trinket M0. They
are not imported the usual way: :func:`load_modules` executes every file into a fresh module
object bound to one emulated board (``_machine``), so several virtual rigs can run in one
process, each with its own ``board``, ``usb_cdc`` and clock. :func:`run_firmware` runs a
firmware file with an ``__import__`` that serves these modules (and the firmware's own
modules, from its folder) to it; everything else (``struct``...) is the real module.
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

def load_modules(machine: Any, firmware_dir: Path = FIRMWARE_DIR) -> dict[str, types.ModuleType]:
    """Fresh host modules bound to ``machine`` (see station.sim.rig.Machine). The firmware's
    own modules (the other ``.py`` files next to code.py) are loaded by :func:`run_firmware`
    when the firmware first imports them, as the board would."""
    modules: dict[str, types.ModuleType] = {}
    for name in HOST_MODULES:
        path = HERE / f"{name}.py"
        module = types.ModuleType(name)
        module.__file__ = str(path)
        module._machine = machine  # type: ignore[attr-defined]
        module._modules = modules  # type: ignore[attr-defined]
        exec(compile(path.read_text(), str(path), "exec"), module.__dict__)
        modules[name] = module
    modules["__firmware_dir__"] = Path(firmware_dir)  # type: ignore[assignment]
    return modules


def firmware_builtins(
    modules: dict[str, types.ModuleType], print_fn: Callable[..., None], firmware_dir: Path
) -> dict[str, Any]:
    """The builtins firmware code runs with: an ``__import__`` that serves the host modules
    above, the firmware's own modules from ``firmware_dir`` (each executed once, with these
    same builtins, as the board would import them), and else the real module (``struct``...)."""
    real_import = builtins.__import__

    def firmware_import(name, globals=None, locals=None, fromlist=(), level=0):
        if level == 0 and name in modules:
            return modules[name]
        source = Path(firmware_dir) / f"{name}.py"
        if level == 0 and "." not in name and source.is_file():
            module = types.ModuleType(name)
            module.__file__ = str(source)
            module.__builtins__ = result  # type: ignore[attr-defined]
            modules[name] = module  # before it runs: the board allows circular imports too
            exec(compile(source.read_text(), str(source), "exec"), module.__dict__)
            return module
        return real_import(name, globals, locals, fromlist, level)

    result = dict(vars(builtins))
    result["__import__"] = firmware_import
    result["print"] = print_fn
    return result


def import_firmware(name: str, modules: dict[str, types.ModuleType]) -> types.ModuleType:
    """One firmware module (e.g. ``ads1115``), imported as the firmware would import it."""
    firmware_dir = Path(modules.get("__firmware_dir__", FIRMWARE_DIR))  # type: ignore[arg-type]
    return firmware_builtins(modules, print, firmware_dir)["__import__"](name)


def run_firmware(
    path: Path, modules: dict[str, types.ModuleType], print_fn: Callable[..., None]
) -> dict[str, Any]:
    """Execute one firmware file (boot.py, code.py) as CircuitPython would; returns its globals."""
    firmware_dir = Path(modules.get("__firmware_dir__", Path(path).parent))  # type: ignore[arg-type]
    namespace: dict[str, Any] = {
        "__name__": "__main__",
        "__file__": str(path),
        "__builtins__": firmware_builtins(modules, print_fn, firmware_dir),
    }
    exec(compile(Path(path).read_text(), str(path), "exec"), namespace)
    return namespace
