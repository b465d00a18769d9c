"""Import force-displacement data from other rigs' CSV files as normal station runs.

Two shapes are read by one parser:

- a generic CSV: a header row naming the columns (``--force-col``/``--disp-col``, or found
  by name: force/load, displacement/position/extension/stroke), units given by option, by the
  header (``Force (mN)``, ``force_n``) or by a units row right under it;
- force-gauge exports whose summary lines (model, date, peak...) come before the column row,
  such as an Imada Force Recorder CSV: ``No.,Force,Unit,Displacement,Unit,Judge,...``, where
  a ``Unit`` column after a value gives that row's unit.

Press and release are found from the displacement (:mod:`station.acquire.segment`). Forces
and displacements that are mostly negative (compression reported negative) are flipped so
that pressing is positive, and the run says so.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from station.acquire.segment import segment
from station.errors import ImportFormatError
from station.storage import layout

FORCE_UNITS_N = {"n": 1.0, "mn": 1e-3, "kn": 1e3, "gf": 9.80665e-3, "g": 9.80665e-3,
                 "kgf": 9.80665, "kg": 9.80665, "lbf": 4.4482216152605, "lb": 4.4482216152605,
                 "ozf": 0.27801385095378125}
DISP_UNITS_MM = {"mm": 1.0, "um": 1e-3, "µm": 1e-3, "μm": 1e-3, "micron": 1e-3, "cm": 10.0,
                 "m": 1e3, "in": 25.4, "inch": 25.4}
TIME_UNITS_S = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "min": 60.0}

FORCE_NAMES = ("force", "load", "force_n", "fz", "荷重")
DISP_NAMES = ("displacement", "disp", "disp_mm", "position", "extension", "stroke", "travel",
              "distance", "deflection", "変位")
TIME_NAMES = ("time", "time_s", "elapsed", "t", "elapsed time", "時間")
#: Imada-style comparator column: present in force-gauge exports, not a contact channel.
GAUGE_MARKERS = ("judge", "no.", "no")

_UNIT_IN_NAME = re.compile(r"^(?P<name>.*?)\s*[\(\[](?P<unit>[^\)\]]+)[\)\]]\s*$")


@dataclass(frozen=True)
class ImportOptions:
    force_col: str | None = None
    force_unit: str | None = None
    disp_col: str | None = None
    disp_unit: str | None = None
    contact_col: str | None = None
    time_col: str | None = None
    auto_sign: bool = True
    #: Rows per second assumed when the file has no time column.
    rate_sps: float = 100.0


@dataclass(frozen=True)
class ImportedData:
    """Parsed FD data in station units, before it is written as a run."""

    time_s: np.ndarray
    force_n: np.ndarray
    disp_mm: np.ndarray
    contact: np.ndarray | None
    direction: np.ndarray
    stroke: np.ndarray
    cycles: int
    source_format: str
    header_lines: tuple[str, ...]
    notes: tuple[str, ...] = field(default_factory=tuple)
    skipped_rows: int = 0


def read_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ImportFormatError(f"cannot read {path}: {exc.strerror or exc}") from exc
    if b"\0" in raw[:4096]:
        raise ImportFormatError(f"{path.name} is a binary file, not CSV")
    for encoding in ("utf-8-sig", "cp932", "latin-1"):
        try:
            return raw.decode(encoding)
        except UnicodeDecodeError:
            continue
    raise ImportFormatError(f"{path.name}: unknown text encoding")  # pragma: no cover


def _delimiter(lines: Sequence[str]) -> str:
    counts = {d: sum(line.count(d) for line in lines[:200]) for d in (",", ";", "\t")}
    return max(counts, key=counts.get) if any(counts.values()) else ","


def _norm(cell: str) -> tuple[str, str | None]:
    """A header cell as (lower-case name, unit from parentheses or None)."""
    cell = cell.strip().strip('"').strip()
    match = _UNIT_IN_NAME.match(cell)
    if match:
        return match["name"].strip().lower(), match["unit"].strip()
    return cell.lower(), None


def _unit_key(unit: str) -> str:
    return unit.strip().lower().replace(" ", "")


def _find(header: list[tuple[str, str | None]], wanted: str | None, candidates: Sequence[str],
          what: str, option: str, required: bool = True) -> int | None:
    names = [name for name, _ in header]
    if wanted is not None:
        key = wanted.strip().lower()
        for i, (name, _) in enumerate(header):
            if name == key or f"{name}" == _norm(wanted)[0]:
                return i
        if wanted.isdigit() and int(wanted) < len(header):
            return int(wanted)
        raise ImportFormatError(f"no column {wanted!r} for {what}; columns: {', '.join(names)}")
    for candidate in candidates:
        for i, name in enumerate(names):
            if name == candidate or name.replace(" ", "_") == candidate:
                return i
    for candidate in candidates:  # looser: a name that starts with a candidate
        for i, name in enumerate(names):
            if len(candidate) > 2 and name.startswith(candidate):
                return i
    if required:
        raise ImportFormatError(f"cannot find the {what} column; give {option} (columns: {', '.join(names)})")
    return None


_NUMBER = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)([A-Za-zµμ]*)$")


def _number(cell: str, decimal_comma: bool) -> float:
    """A numeric cell; a unit glued to the number (``1.25N``) is tolerated."""
    text = cell.strip().strip('"').replace(" ", "")
    if decimal_comma:
        text = text.replace(",", ".")
    match = _NUMBER.match(text)
    if not match:
        return float(text)  # raises ValueError, or parses nan/inf
    return float(match.group(1))


def _time_s(cell: str, decimal_comma: bool) -> float:
    """Seconds from a number or a clock time (``hh:mm:ss.ss``); NaN when unreadable."""
    text = cell.strip().strip('"')
    if ":" in text:
        try:
            parts = [float(p.replace(",", ".")) for p in text.split(":")]
        except ValueError:
            return math.nan
        seconds = 0.0
        for part in parts:
            seconds = seconds * 60 + part
        return seconds
    try:
        return _number(text, decimal_comma)
    except ValueError:
        return math.nan


def _header_row(rows: list[list[str]], opts: ImportOptions) -> int:
    for i, row in enumerate(rows[:500]):
        names = [_norm(c)[0] for c in row]
        def has(wanted: str | None, candidates: Sequence[str]) -> bool:
            if wanted is not None:
                return wanted.strip().lower() in names or _norm(wanted)[0] in names
            return any(n == c or (len(c) > 2 and n.startswith(c)) for n in names for c in candidates)
        if has(opts.force_col, FORCE_NAMES) and has(opts.disp_col, DISP_NAMES):
            return i
    raise ImportFormatError(
        "no column row with a force and a displacement column found in the first 500 lines; "
        "give --force-col and --disp-col"
    )


def _scale(unit: str | None, table: dict[str, float], what: str, option: str) -> float:
    if unit is None:
        raise ImportFormatError(f"cannot tell the {what} unit; give {option} ({'|'.join(sorted(table))})")
    key = _unit_key(unit)
    if key not in table:
        raise ImportFormatError(f"unknown {what} unit {unit!r}; known: {', '.join(sorted(table))}")
    return table[key]


def _unit_from_name(name: str, table: dict[str, float]) -> str | None:
    """``force_n`` -> ``n``, ``disp_mm`` -> ``mm``."""
    if "_" in name:
        tail = name.rsplit("_", 1)[1]
        if tail in table:
            return tail
    return None


def parse_fd_csv(path: str | Path, opts: ImportOptions = ImportOptions()) -> ImportedData:
    """Parse a generic or force-gauge CSV into station units (see the module docstring)."""
    path = Path(path)
    text = read_text(path)
    lines = text.splitlines()
    if not lines:
        raise ImportFormatError(f"{path.name} is empty")
    delim = _delimiter(lines)
    rows = list(csv.reader(io.StringIO(text), delimiter=delim))
    h = _header_row(rows, opts)
    header = [_norm(c) for c in rows[h]]
    fi = _find(header, opts.force_col, FORCE_NAMES, "force", "--force-col")
    di = _find(header, opts.disp_col, DISP_NAMES, "displacement", "--disp-col")
    ti = _find(header, opts.time_col, TIME_NAMES, "time", "--time-col", required=False)
    ci = _find(header, opts.contact_col, (), "contact", "--contact-col") if opts.contact_col else None
    names = [n for n, _ in header]
    gauge = any(m in names for m in GAUGE_MARKERS) and ("unit" in names)
    # Per-row unit columns, as in Imada exports: the "Unit" cell right after a value.
    f_unit_col = fi + 1 if fi + 1 < len(names) and names[fi + 1] == "unit" else None
    d_unit_col = di + 1 if di + 1 < len(names) and names[di + 1] == "unit" else None
    decimal_comma = delim == ";"

    body = rows[h + 1:]
    units_row: list[str] | None = None
    if body:
        try:
            _number(body[0][fi], decimal_comma)
        except (ValueError, IndexError):
            units_row = body[0]
            body = body[1:]

    def column_unit(index: int, table: dict[str, float], option_unit: str | None) -> str | None:
        if option_unit:
            return option_unit
        if header[index][1]:
            return header[index][1]
        if units_row is not None and index < len(units_row) and units_row[index].strip():
            return units_row[index].strip().strip("()[]")
        return _unit_from_name(header[index][0], table)

    f_unit = column_unit(fi, FORCE_UNITS_N, opts.force_unit)
    d_unit = column_unit(di, DISP_UNITS_MM, opts.disp_unit)
    t_unit = column_unit(ti, TIME_UNITS_S, None) if ti is not None else None
    if f_unit is None and f_unit_col is None:
        _scale(None, FORCE_UNITS_N, "force", "--force-unit")
    if d_unit is None and d_unit_col is None:
        _scale(None, DISP_UNITS_MM, "displacement", "--disp-unit")
    f_scale = _scale(f_unit, FORCE_UNITS_N, "force", "--force-unit") if f_unit else None
    d_scale = _scale(d_unit, DISP_UNITS_MM, "displacement", "--disp-unit") if d_unit else None
    t_scale = TIME_UNITS_S.get(_unit_key(t_unit), 1.0) if t_unit else (
        1e-3 if ti is not None and header[ti][0].endswith("_ms") else 1.0)

    force, disp, times, contact = [], [], [], []
    skipped = 0
    for row in body:
        if not any(cell.strip() for cell in row):
            continue
        try:
            f = _number(row[fi], decimal_comma)
            d = _number(row[di], decimal_comma)
            fs = f_scale if f_scale is not None else _scale(row[f_unit_col], FORCE_UNITS_N, "force", "--force-unit")
            ds = d_scale if d_scale is not None else _scale(row[d_unit_col], DISP_UNITS_MM, "displacement", "--disp-unit")
            t = _time_s(row[ti], decimal_comma) * t_scale if ti is not None and ti < len(row) else math.nan
            c = _contact(row[ci]) if ci is not None else 0
        except (ValueError, IndexError):
            skipped += 1
            continue
        except ImportFormatError as exc:
            raise ImportFormatError(f"{path.name}, line {h + 2 + len(force) + skipped}: {exc}") from exc
        if not (math.isfinite(f) and math.isfinite(d)):
            skipped += 1
            continue
        force.append(f * fs)
        disp.append(d * ds)
        times.append(t)
        contact.append(c)
    if len(force) < 2:
        raise ImportFormatError(f"{path.name}: fewer than 2 rows of numbers under the column row")

    force_n = np.asarray(force)
    disp_mm = np.asarray(disp)
    notes: list[str] = []
    if opts.auto_sign:
        if _mostly_negative(force_n):
            force_n, notes = -force_n, notes + ["force sign flipped (compression negative in the file)"]
        if _mostly_negative(disp_mm - disp_mm[0]):
            disp_mm, notes = -disp_mm, notes + ["displacement sign flipped (pressing negative in the file)"]
    time_s = np.asarray(times)
    if ti is None or not np.all(np.isfinite(time_s)):
        time_s = np.arange(len(force_n)) / opts.rate_sps
        notes.append(f"no time column: time is the row number at {opts.rate_sps:g} rows/s")
    else:
        time_s = time_s - time_s[0]
    direction, stroke, cycles = segment(time_s, disp_mm)
    return ImportedData(
        time_s=time_s, force_n=force_n, disp_mm=disp_mm,
        contact=np.asarray(contact, dtype="u1") if ci is not None else None,
        direction=direction, stroke=stroke, cycles=cycles,
        source_format="force-gauge" if gauge or h > 0 else "csv",
        header_lines=tuple(lines[:h + 1][-40:]), notes=tuple(notes), skipped_rows=skipped,
    )


def _contact(cell: str) -> int:
    text = cell.strip().lower()
    if text in ("1", "true", "on", "yes", "closed", "x"):
        return 1
    if text in ("0", "false", "off", "no", "open", ""):
        return 0
    return int(float(text) != 0)


def _mostly_negative(values: np.ndarray) -> bool:
    lo, hi = float(np.min(values)), float(np.max(values))
    return lo < 0 and hi < 0.2 * abs(lo)


def to_rows(data: ImportedData) -> np.ndarray:
    """The parsed data as run rows (raw counts zero: the source had none)."""
    rows = layout.empty_rows(len(data.force_n))
    rows["time_s"] = data.time_s
    rows["seq"] = np.arange(len(rows))
    rows["force_n"] = data.force_n
    rows["disp_mm"] = data.disp_mm
    rows["direction"] = data.direction
    rows["stroke"] = data.stroke
    if data.contact is not None:
        rows["contact"] = data.contact
    return rows


def import_file(path: str | Path, runs_dir: str | Path, *, sample: str | None = None,
                batch: str = "imported", cut: int = 1, operator: str = "",
                opts: ImportOptions = ImportOptions(), **writer_kwargs) -> Path:
    """Parse ``path`` and store it as a new run; returns the run file's path."""
    from station.storage.writer import RunWriter

    path = Path(path)
    data = parse_fd_csv(path, opts)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    extra = {
        "import": {
            "file": path.name, "sha256": digest, "format": data.source_format,
            "header_lines": list(data.header_lines), "notes": list(data.notes),
            "skipped_rows": data.skipped_rows, "options": {k: v for k, v in opts.__dict__.items()},
        }
    }
    writer = RunWriter.create(
        runs_dir, sample=sample or path.stem, batch=batch, cut=cut, operator=operator,
        source=f"import:{data.source_format}:{path.name}", extra=extra,
        has_contact=data.contact is not None, **writer_kwargs,
    )
    try:
        writer.append(to_rows(data))
    except BaseException as exc:
        writer.close("failed", str(exc))
        raise
    writer.close("ok", "; ".join(data.notes), cycles=data.cycles)
    return writer.path
