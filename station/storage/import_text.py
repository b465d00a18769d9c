"""Text-level reading of other rigs' exports: encodings, separators, numbers, units, clock times.

Pure functions; :mod:`station.storage.importers` builds the table reading on top of them.
"""

from __future__ import annotations

import codecs
import math
import re
import unicodedata
from collections import Counter
from typing import Sequence

from station.errors import ImportFormatError

#: Multipliers to N. ``g``/``kg`` on a force gauge mean gram-/kilogram-force.
FORCE_UNITS_N = {
    "n": 1.0, "mn": 1e-3, "kn": 1e3, "dan": 10.0, "cn": 1e-2,
    "gf": 9.80665e-3, "g": 9.80665e-3, "kgf": 9.80665, "kg": 9.80665, "kp": 9.80665,
    "lbf": 4.4482216152605, "lb": 4.4482216152605, "lbs": 4.4482216152605,
    "ozf": 0.27801385095378125, "oz": 0.27801385095378125,
    "newton": 1.0, "newtons": 1.0, "gram": 9.80665e-3, "grams": 9.80665e-3, "gram-force": 9.80665e-3,
}
#: Multipliers to mm.
DISP_UNITS_MM = {
    "mm": 1.0, "um": 1e-3, "µm": 1e-3, "micron": 1e-3, "microns": 1e-3, "cm": 10.0, "m": 1e3,
    "in": 25.4, "inch": 25.4, "inches": 25.4, "mil": 0.0254, "thou": 0.0254,
    "millimeter": 1.0, "millimeters": 1.0, "millimetre": 1.0, "millimetres": 1.0,
}
#: Multipliers to s.
TIME_UNITS_S = {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0,
                "ms": 1e-3, "msec": 1e-3, "min": 60.0, "h": 3600.0}

_BINARY_KINDS = (
    (b"\x89HDF\r\n\x1a\n", "an HDF5 file (a station run?), not an export; open it with station show"),
    (b"PK\x03\x04", "a zip file (an Excel .xlsx workbook?): save the sheet as CSV and import that"),
    (b"\xd0\xcf\x11\xe0", "an old Excel/Office file (.xls): save the sheet as CSV and import that"),
    (b"%PDF", "a PDF report, not a data export"),
)
_CJK = re.compile(r"[\u3040-\u30ff\u3400-\u9fff\uff01-\uff5e]")
_HALFWIDTH_KANA = re.compile(r"[\uff61-\uff9f]")


def unit_key(unit: str) -> str:
    """A unit as a lookup key: brackets, spaces and case dropped, the micro signs unified."""
    text = unicodedata.normalize("NFKC", unit).strip().strip("()[]{}<>").strip().lower().replace(" ", "")
    return text.replace("μ", "µ")


def decode(raw: bytes, name: str) -> tuple[str, str]:
    """The text of a file and the encoding used.

    BOMs first (UTF-8, UTF-16, as Excel writes them); then strict UTF-8; then Shift-JIS
    (Japanese gauges' software) only when it yields Japanese characters; else cp1252, the
    Windows default elsewhere (``µ``, ``°``), with Latin-1 as the last resort (it never fails).
    """
    if raw.startswith(codecs.BOM_UTF8):
        return raw[len(codecs.BOM_UTF8):].decode("utf-8", errors="replace"), "utf-8-sig"
    for bom, enc in ((codecs.BOM_UTF16_LE, "utf-16-le"), (codecs.BOM_UTF16_BE, "utf-16-be")):
        if raw.startswith(bom):
            return raw[len(bom):].decode(enc, errors="replace"), "utf-16"
    for magic, what in _BINARY_KINDS:
        if raw.startswith(magic):
            raise ImportFormatError(f"{name} is {what}")
    head = raw[:4096]
    if b"\0" in head:
        # UTF-16 without a BOM: ASCII text has a zero in every other byte, and only there.
        even, odd = head[0::2], head[1::2]
        for enc, zeros, chars in (("utf-16-le", odd, even), ("utf-16-be", even, odd)):
            if zeros.count(0) >= 0.9 * len(zeros) and chars.count(0) <= 0.05 * len(chars):
                return raw.decode(enc, errors="replace"), enc
        raise ImportFormatError(f"{name} is a binary file, not a text export (CSV/TXT)")
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError:
        pass
    try:
        text = raw.decode("cp932")
        if _CJK.search(text) and not _HALFWIDTH_KANA.search(text):
            return text, "shift_jis"
    except UnicodeDecodeError:
        pass
    try:
        return raw.decode("cp1252"), "cp1252"
    except UnicodeDecodeError:
        return raw.decode("latin-1"), "latin-1"


def sniff_delimiter(lines: Sequence[str]) -> str:
    """Tab, semicolon or comma: the one that splits most of the file's last lines (the data,
    past any summary lines) into the same number of cells. Ties go to tab, then semicolon: a
    file with decimal commas has steady comma counts too."""
    sample = [line for line in lines[-400:] if line.strip()]
    if not sample:
        return ","
    best, best_score = None, 0
    for delim in ("\t", ";", ","):
        counts = Counter(n for n in (line.count(delim) for line in sample) if n > 0)
        if not counts:
            continue
        score = counts.most_common(1)[0][1]
        if score > best_score:
            best, best_score = delim, score
    if best is not None and best_score >= 0.5 * len(sample):
        return best
    if sum(len(line.split()) >= 2 for line in sample) >= 0.8 * len(sample):
        return " "
    return best or ","


_DECIMAL_COMMA = re.compile(r"^\s*\"?[+-]?\d*,\d+\"?\s*$")
_DECIMAL_POINT = re.compile(r"^\s*\"?[+-]?\d*\.\d+\"?\s*$")


def uses_decimal_comma(rows: Sequence[Sequence[str]], delimiter: str) -> bool:
    """Whether numbers are written ``0,25`` (only possible when comma is not the separator)."""
    if delimiter == ",":
        return False
    commas = points = 0
    for row in rows[-400:]:
        for cell in row:
            if _DECIMAL_COMMA.match(cell):
                commas += 1
            elif _DECIMAL_POINT.match(cell):
                points += 1
    return commas > points


_NUMBER = re.compile(r"^([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(.*)$")
_THOUSANDS = re.compile(r"^[+-]?\d{1,3}(?:,\d{3})+(?:\.\d*)?")
_GLUED_UNIT = re.compile(r"^\s*([A-Za-zµμ°][A-Za-zµμ°/]*)\s*$")
_DIGIT_SPACE = re.compile(r"(?<=\d)[ \u00a0\u202f](?=\d)")


def parse_number(cell: str, decimal_comma: bool = False) -> tuple[float, str | None]:
    """A numeric cell as (value, unit glued to it or None): ``-1.25``, ``1,25`` (decimal
    comma), ``1,234.5`` (thousands), ``+3.00N``, ``12 gf``. Raises ValueError otherwise."""
    text = _DIGIT_SPACE.sub("", cell.strip().strip('"').strip())
    if not text:
        raise ValueError("empty cell")
    if decimal_comma:
        if "," in text:
            text = text.replace(".", "").replace(",", ".")
    elif "," in text and _THOUSANDS.match(text):
        text = text.replace(",", "")
    match = _NUMBER.match(text)
    if not match:
        low = text.lower()
        if low in ("nan", "inf", "-inf", "+inf"):
            return float(low), None
        raise ValueError(f"not a number: {cell!r}")
    rest = match.group(2)
    if not rest.strip():
        return float(match.group(1)), None
    glued = _GLUED_UNIT.match(rest)
    if glued is None:
        raise ValueError(f"not a number: {cell!r}")
    return float(match.group(1)), glued.group(1)


def is_number(cell: str, decimal_comma: bool = False) -> bool:
    try:
        parse_number(cell, decimal_comma)
    except ValueError:
        return False
    return True


_CLOCK = re.compile(
    r"^(?:\d{1,4}[-/.]\d{1,2}[-/.]\d{1,4}[ T]+)?"
    r"(\d{1,3}(?::\d{1,2}){1,2}(?:[.,]\d+)?)\s*([AaPp][Mm])?$"
)


def parse_time_s(cell: str, decimal_comma: bool = False) -> float:
    """Seconds from a number (s), or from a clock or elapsed time: ``10:30:52 AM``,
    ``2026/12/01 10:15:22.5``, ``00:01:02.25``, ``01:02.5`` (min:s). NaN when unreadable."""
    text = cell.strip().strip('"').strip()
    match = _CLOCK.match(text)
    if match:
        parts = [float(p.replace(",", ".")) for p in match.group(1).split(":")]
        ampm = (match.group(2) or "").lower()
        if len(parts) == 2 and not ampm:
            parts = [0.0] + parts  # elapsed min:s
        elif len(parts) == 2:
            parts = parts + [0.0]
        hours, minutes, seconds = parts
        if ampm == "pm" and hours < 12:
            hours += 12
        elif ampm == "am" and hours == 12:
            hours = 0
        return hours * 3600 + minutes * 60 + seconds
    try:
        return parse_number(text, decimal_comma)[0]
    except ValueError:
        return math.nan


def known_unit(cell: str) -> str | None:
    """"force", "disp" or "time" when the cell names a unit of that kind, else None."""
    key = unit_key(cell)
    if not key:
        return None
    if key in FORCE_UNITS_N:
        return "force"
    if key in DISP_UNITS_MM:
        return "disp"
    if key in TIME_UNITS_S:
        return "time"
    return None
