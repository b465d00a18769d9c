"""The files copied to the board: only Trinket M0 modules, MicroPython syntax, small ints."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from station.firmware_install import FIRMWARE_DIR as FIRMWARE
from station.firmware_install import board_modules, plan_install

BOARD_FILES = tuple(f.dest for f in plan_install().files)

# Built-in modules of CircuitPython 9.x on the Adafruit Trinket M0 (SAMD21, a small build).
# Source: the "Module Support Matrix" of the CircuitPython docs
# (https://docs.circuitpython.org/en/stable/shared-bindings/support_matrix.html, row
# "Adafruit Trinket M0") and the SAMD21 small-build defaults (CIRCUITPY_* ON for non-full
# builds: board, busio, digitalio, math, microcontroller, os, struct, supervisor, time, ...),
# plus the language built-ins of every build (builtins, gc, micropython, sys, array,
# collections). Written from those pages; the matrix row itself was not re-read when this
# list was made, so keep the firmware to the core of it (the firmware uses board, digitalio,
# gc, supervisor, time, usb_cdc, struct, micropython). Not on this board: json, binascii,
# adafruit_bus_device (built in on bigger boards only), typing, dataclasses, re, io, select,
# traceback.
TRINKET_M0_BUILTINS = frozenset({
    "analogio", "array", "board", "builtins", "busio", "collections", "digitalio", "gc", "math",
    "microcontroller", "micropython", "neopixel_write", "nvm", "os", "pwmio", "random", "rtc",
    "storage", "struct", "supervisor", "sys", "time", "touchio", "usb_cdc", "usb_hid", "usb_midi",
})
# The firmware's own modules, copied next to code.py by `station firmware install` (no library
# goes under lib/: the ADS1115 is driven at register level).
COPIED = frozenset(board_modules())


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path.name}: relative import"
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("name", BOARD_FILES)
def test_firmware_imports_only_modules_on_a_trinket_m0(name):
    modules = imported_modules(FIRMWARE / name)
    assert modules <= TRINKET_M0_BUILTINS | COPIED, modules - TRINKET_M0_BUILTINS - COPIED
    assert "station" not in modules  # the firmware never imports host code


@pytest.mark.parametrize("name", BOARD_FILES)
def test_firmware_avoids_constructs_the_m0_build_lacks(name):
    tree = ast.parse((FIRMWARE / name).read_text())
    for node in ast.walk(tree):
        assert not isinstance(node, ast.JoinedStr), f"{name}:{node.lineno}: f-string"
        assert not isinstance(node, (ast.AnnAssign,)), f"{name}:{node.lineno}: annotation"
        if isinstance(node, ast.Constant) and isinstance(node.value, int):
            assert abs(node.value) < 2**30, f"{name}:{node.lineno}: long int {node.value}"
        if isinstance(node, ast.FunctionDef):
            assert node.returns is None and all(a.annotation is None for a in node.args.args), (
                f"{name}:{node.lineno}: type annotations"
            )


@pytest.mark.parametrize("name", BOARD_FILES)
def test_firmware_compiles_with_mpy_cross(name, tmp_path):
    mpy_cross = Path(sys.executable).with_name("mpy-cross")
    if not mpy_cross.exists():
        pytest.skip("mpy-cross is not installed in this venv")
    result = subprocess.run(
        [str(mpy_cross), "-o", str(tmp_path / "out.mpy"), str(FIRMWARE / name)],
        capture_output=True, text=True, timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out.mpy").stat().st_size > 0


def test_protocol_keeps_device_ints_small():
    from station.firmware import protocol as wire

    assert wire.SEQ_MODULUS <= 2**29 and wire.TICKS_MODULUS == 2**29
    assert wire.MAX_PAYLOAD <= 255
    assert all(v < 2**16 for v in wire.CRC_TABLE)


ALLOCATING_CALLS = {"bytes", "bytearray", "list", "dict", "str", "tuple", "set", "memoryview",
                    "format", "join", "encode", "decode", "split", "pack", "pack_text"}


def _call_name(node: ast.AST) -> str:
    if not isinstance(node, ast.Call):
        return ""
    return node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")


def _allocations(function: ast.FunctionDef) -> list[str]:
    """Constructs in a function body that allocate on MicroPython (error reports excepted)."""
    skip = {id(sub) for node in ast.walk(function) if _call_name(node) == "error" for sub in ast.walk(node)}
    found = []
    for node in ast.walk(function):
        if id(node) in skip:
            continue
        if _call_name(node) in ALLOCATING_CALLS:
            found.append(f"line {node.lineno}: {_call_name(node)}()")
        elif isinstance(node, (ast.Slice, ast.List, ast.Dict, ast.Set, ast.JoinedStr, ast.ListComp)):
            found.append(f"line {getattr(node, 'lineno', '?')}: {type(node).__name__}")
    return found


def _function(tree: ast.AST, name: str) -> ast.FunctionDef:
    return next(n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == name)


def test_the_sample_path_allocates_nothing():
    """step (code.py), the register reads and the packers it calls build no objects per
    sample (measured on micropython-m0 too: tests/firmware/test_on_micropython_m0.py)."""
    code = ast.parse((FIRMWARE / "code.py").read_text())
    proto = ast.parse((FIRMWARE / "protocol.py").read_text())
    chip = ast.parse((FIRMWARE / "ads1115.py").read_text())
    functions = [_function(code, "step"), _function(chip, "read"), _function(chip, "register"),
                 _function(proto, "pack_sample"), _function(proto, "seal"),
                 _function(proto, "crc16")]
    for function in functions:
        assert _allocations(function) == [], function.name
    # and the check can fail: pack_text allocates its frame
    assert _allocations(_function(proto, "pack_text"))
