"""Import force-displacement data from other rigs' exports as normal station runs.

One reader handles the shapes real exports take (``docs/import.md`` lists the formats and
where their descriptions come from):

- any text encoding a lab PC writes (UTF-8 with or without BOM, UTF-16, cp1252, Shift-JIS),
  tab, semicolon or comma separated, decimal points or decimal commas;
- a preamble of summary lines (model, date, peak, ``MAX FORCE = ...``) before the data, found
  as the longest block of numeric rows;
- a column row above the data (the nearest row naming a force column), with units in the
  names (``Load [lbF]``, ``Force (N)``, ``force_gf``), in a units row under it (``(s),(mm),(N)``),
  in a ``Unit`` column after each value (Imada), glued to the numbers (``1.25N``), or in a
  ``UNIT = gf,mm`` summary line for files with no column row;
- run prefixes (``Latest: Force (N)``, ``Run 1: ...``), several runs side by side (the first
  is read and the run says so), an optional contact column (0/1, ON/OFF, true/false).

Press and release are found from the displacement of the whole recording
(:mod:`station.storage.import_strokes`: turns at the middle of each dwell). Forces or
displacements that are mostly negative (compression reported negative) are flipped so that
pressing is positive, and the run says so.
"""

from __future__ import annotations

import csv
import hashlib
import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from station.errors import ImportFormatError
from station.storage import layout
from station.storage.import_strokes import split_strokes
from station.storage.import_text import (
    DISP_UNITS_MM,
    FORCE_UNITS_N,
    TIME_UNITS_S,
    decode,
    is_number,
    known_unit,
    parse_number,
    parse_time_s,
    sniff_delimiter,
    unit_key,
    uses_decimal_comma,
)

FORCE_NAMES = ("force", "load", "kraft", "fuerza", "forza", "force value", "measured force",
               "fz", "荷重", "試験力", "力")
DISP_NAMES = ("displacement", "disp", "position", "extension", "stroke", "travel", "distance",
              "deflection", "deformation", "compression", "elongation", "depth", "crosshead", "weg",
              "desplazamiento", "déplacement", "deplacement", "変位", "ストローク", "位置", "距離")
TIME_NAMES = ("time", "elapsed time", "elapsed", "zeit", "tiempo", "temps", "t", "時間", "経過時間")
CONTACT_NAMES = ("contact", "switch", "continuity", "actuation", "actuated", "electrical",
                 "circuit", "switch state", "contact state", "key state", "pressed", "signal",
                 "trigger", "接点")
UNIT_COLUMN_NAMES = ("unit", "units", "単位")
#: Columns that derive from a measurement without being one (comparator verdicts, peaks).
_NOT_A_SIGNAL = ("judge", "peak", "max", "min", "unit", "判定", "ratio", "speed", "rate",
                 "stress", "strain", "energy", "work")

_UNIT_IN_NAME = re.compile(r"^(?P<name>.*?)\s*[\(\[](?P<unit>[^\)\]]*)[\)\]]\s*$")
_UNIT_AFTER = re.compile(r"^(?P<name>.+?)\s*(?:/|,|\s+in\s+)\s*(?P<unit>[^\s/,]+)\s*$", re.IGNORECASE)
_RUN_PREFIX = re.compile(r"^(?P<run>latest|run\s*\d+|data\s*set\s*\d+|set\s*\d+|trial\s*\d+)\s*[:|]\s*",
                         re.IGNORECASE)
_PREAMBLE_KV = re.compile(r"^\s*(?P<key>[^=:]+?)\s*[=:]\s*(?P<value>.*)$")

CONTACT_ON = ("1", "true", "on", "yes", "closed", "close", "x", "h", "high", "make", "made")
CONTACT_OFF = ("0", "false", "off", "no", "open", "", "l", "low", "break", "-", "--")


@dataclass(frozen=True)
class ImportOptions:
    """Column mapping and units given by the user; None means "find it in the file".

    A column is named as in the file (with or without its unit, case-insensitive) or by its
    number, 1 for the first column.
    """

    force_col: str | None = None
    force_unit: str | None = None
    disp_col: str | None = None
    disp_unit: str | None = None
    contact_col: str | None = None
    time_col: str | None = None
    time_unit: str | None = None
    auto_sign: bool = True
    #: Rows per second assumed when neither a time column nor a summary line gives the rate.
    rate_sps: float = 100.0


@dataclass(frozen=True)
class Column:
    """One column of the table: position, name as written, lookup key and unit (if known)."""

    index: int
    name: str
    key: str
    unit: str | None = None
    run: str | None = None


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
    encoding: str = "utf-8"
    delimiter: str = ","
    decimal_comma: bool = False
    columns: dict = field(default_factory=dict)
    """What was read: {"force": {"column": name, "unit": unit}, "displacement": ..., ...}."""
    sign: dict = field(default_factory=dict)
    """{"force": "as in file" | "flipped", "displacement": ...}."""


# --------------------------------------------------------------------------------------------
# reading the table


def read_text(path: Path) -> tuple[str, str]:
    """The file's text and its encoding (see :func:`station.storage.import_text.decode`)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ImportFormatError(f"cannot read {path}: {exc.strerror or exc}") from exc
    if not raw.strip():
        raise ImportFormatError(f"{path.name} is empty")
    return decode(raw, path.name)


def _rows(text: str, delimiter: str) -> tuple[list[list[str]], list[int]]:
    """Cells of every row and the (1-based) line number each row starts on."""
    lines = text.splitlines()
    if delimiter == " ":
        return [line.split() for line in lines], list(range(1, len(lines) + 1))
    reader = csv.reader(lines, delimiter=delimiter)
    rows, line_nos = [], []
    start = 1
    for row in reader:
        rows.append(row)
        line_nos.append(start)
        start = reader.line_num + 1
    return rows, line_nos


def _numeric_count(row: Sequence[str], decimal_comma: bool) -> int:
    return sum(1 for cell in row if cell.strip() and is_number(cell, decimal_comma))


def _data_start(rows: list[list[str]], decimal_comma: bool) -> int:
    """First row of the longest block of rows with at least two numbers (the data), less up
    to two leading rows shaped unlike the rows after them (an interval line and a date row of
    six numbers before a gauge's samples)."""
    best = (0, -1)
    start = None
    for i, row in enumerate(rows + [[]]):
        if _numeric_count(row, decimal_comma) >= 2:
            if start is None:
                start = i
        elif start is not None:
            if i - start > best[0]:
                best = (i - start, start)
            start = None
    length, first = best
    if length < 1:
        raise ImportFormatError("no rows of numbers (force and displacement samples) found")
    widths = [len([c for c in row if c.strip()]) for row in rows[first:first + length]]
    skip = 0
    while skip < min(2, length - 2) and widths[skip] != widths[skip + 1]:
        skip += 1
    return first + skip


def split_name(cell: str) -> Column:
    """A header cell as a Column (index 0; the caller sets it)."""
    text = cell.strip().strip('"').strip().lstrip("\ufeff")
    run = None
    match = _RUN_PREFIX.match(text)
    if match:
        run = match["run"].strip()
        text = text[match.end():]
    unit = None
    match = _UNIT_IN_NAME.match(text)
    if match and match["name"].strip():
        text, unit = match["name"], match["unit"].strip() or None
    if unit is None:
        match = _UNIT_AFTER.match(text)
        if match and known_unit(match["unit"]) is not None:  # Kraft/N, "Force, N", Force in N
            text, unit = match["name"], match["unit"]
    key = re.sub(r"\s+", " ", text.strip().lower())
    if unit is None and "_" in key:
        tail = key.rsplit("_", 1)[1]
        if known_unit(tail) is not None:  # force_gf, disp_mm, time_s
            unit, key = tail, key.rsplit("_", 1)[0]
    return Column(0, cell.strip().strip('"').strip(), key, unit, run)


def _matches(key: str, candidates: Sequence[str]) -> tuple[int, int]:
    """How well a column key matches a list of names, as (tier, -rank): tier 3 exact, 2 a
    prefix, 1 a word of it, 0 none; among equal tiers the name earlier in the list wins
    (``Displacement`` over ``Position`` in an Imada export that has both)."""
    if any(bad in key for bad in _NOT_A_SIGNAL):
        return (0, 0)
    words = re.split(r"[\s_\-./]+", key)
    best = (0, 0)
    for rank, cand in enumerate(candidates):
        if key == cand or key.replace("_", " ") == cand:
            tier = 3
        elif len(cand) > 2 and key.startswith(cand) and not key[len(cand):len(cand) + 1].isalpha():
            tier = 2
        elif len(cand) > 2 and cand in words:
            tier = 1
        elif len(cand) <= 2 and not cand.isascii() and cand in key:
            tier = 1
        else:
            continue
        best = max(best, (tier, -rank))
    return best


def _header_row(rows: list[list[str]], data_start: int, opts: ImportOptions,
                decimal_comma: bool = False) -> int | None:
    """The nearest row above the longest data block that names a force column (or the user's
    column); rows of numbers in between (data above a glitch row) are passed over."""
    wanted = opts.force_col if opts.force_col and not opts.force_col.isdigit() else None
    for i in range(data_start - 1, -1, -1):
        row = rows[i]
        cells = [c for c in row if c.strip()]
        if len(cells) < 2 or _numeric_count(row, decimal_comma) * 2 > len(cells) or any(" = " in c for c in cells):
            continue  # data above a glitch, or a summary line (``MAX FORCE = 195.5,3.965``)
        cols = [split_name(c) for c in row]
        if wanted is not None:
            if any(_is_named(c, wanted) for c in cols):
                return i
        elif any(_matches(c.key, FORCE_NAMES)[0] for c in cols):
            return i
    return None


def _is_named(col: Column, wanted: str) -> bool:
    w = wanted.strip().lower()
    return bool(w) and (w == col.name.lower() or w == col.key or split_name(wanted).key == col.key)


def _units_row(rows: list[list[str]], header: int, data_start: int) -> list[str] | None:
    """The row of units between the column row and the data (Bluehill, Vernier), if any."""
    for i in range(data_start - 1, header, -1):
        cells = [c.strip().strip('"') for c in rows[i] if c.strip()]
        if cells and any(known_unit(c) for c in cells) and not any(is_number(c) for c in cells):
            return rows[i]
    return None


def _pick(cols: Sequence[Column], wanted: str | None, candidates: Sequence[str],
          taken: set[int], usable: set[int] | None = None) -> tuple[Column | None, list[Column]]:
    """The column the user named, or the best match by name (a column whose first data cell
    can be read beats one whose cannot, e.g. Imada's ``Position`` full of ``--``); also the
    other columns that match as well (other runs of the same quantity)."""
    if wanted is not None:
        for col in cols:
            if _is_named(col, wanted):
                return col, []
        if wanted.strip().isdigit():
            n = int(wanted)
            if 1 <= n <= len(cols):
                return cols[n - 1], []
        names = ", ".join(c.name for c in cols if c.name) or "none"
        raise ImportFormatError(f"no column {wanted!r} in the file (columns: {names})")
    scored = [((usable is None or c.index in usable, *_matches(c.key, candidates)), c)
              for c in cols if c.index not in taken]
    scored = [(score, c) for score, c in scored if score[1] > 0]
    if not scored:
        return None, []
    top = max(score for score, _ in scored)
    best = [c for score, c in scored if score == top]
    return best[0], best[1:]


@dataclass(frozen=True)
class _Layout:
    header: int | None
    data_start: int
    force: Column
    disp: Column
    time: Column | None
    contact: Column | None
    unit_cols: dict  # value column index -> unit column index
    fmt: str
    notes: tuple[str, ...]
    preamble: dict  # summary lines above the column row (or the data): {key: [values]}


def _preamble(rows: list[list[str]], end: int) -> dict[str, list[str]]:
    """Summary lines as {lower-case key: [values]}: ``Key,v1,v2`` or ``KEY = v1,v2``."""
    out: dict[str, list[str]] = {}
    for row in rows[:end]:
        cells = [c.strip().strip('"') for c in row]
        if not cells or not cells[0]:
            continue
        match = _PREAMBLE_KV.match(cells[0])
        if match and match["value"].strip():
            key, values = match["key"], [match["value"].strip()] + cells[1:]
        else:
            key, values = cells[0].rstrip(":="), cells[1:]
        out.setdefault(key.strip().lower(), [v for v in values if v != ""])
    return out


def _headerless(rows: list[list[str]], data_start: int, pre: dict[str, list[str]],
                opts: ImportOptions, decimal_comma: bool) -> tuple[list[Column], dict, str]:
    """Columns for data with no column row: from per-row unit cells (``12.3,gf,0.50,mm``),
    from a ``UNIT = gf,mm`` summary line (Imada high-resolution export), or from the user's
    column numbers."""
    first = rows[data_start]
    cols: list[Column] = []
    unit_cols: dict[int, int] = {}
    kinds = {"force": "force", "disp": "displacement", "time": "time"}
    for i, cell in enumerate(first):
        if not is_number(cell, decimal_comma):
            continue
        nxt = first[i + 1] if i + 1 < len(first) else ""
        kind = known_unit(nxt) if not is_number(nxt, decimal_comma) else None
        if kind:
            cols.append(Column(i, f"column {i + 1}", kinds[kind], None))
            unit_cols[i] = i + 1
    if any(c.key == "force" for c in cols) and any(c.key == "displacement" for c in cols):
        return cols, unit_cols, "gauge-per-row-units"
    units = pre.get("unit") or pre.get("units") or pre.get("単位")
    numeric = [i for i, cell in enumerate(first) if is_number(cell, decimal_comma)]
    if units:
        cols = []
        for i, unit in zip(numeric, units):
            kind = known_unit(unit)
            if kind:
                cols.append(Column(i, f"column {i + 1}", kinds[kind], unit))
        if any(c.key == "force" for c in cols) and any(c.key == "displacement" for c in cols):
            fmt = "imada-highres" if "max force" in pre else "headerless"
            return cols, {}, fmt
    if opts.force_col and opts.disp_col:
        return [Column(i, f"column {i + 1}", f"column {i + 1}", None)
                for i in range(len(first))], {}, "headerless"
    raise ImportFormatError(
        f"no column names above the data; give --force-col and --disp-col as column numbers "
        f"(1 = first; the data has {len(numeric)} numeric columns)")


def _layout(rows: list[list[str]], data_start: int, opts: ImportOptions,
            decimal_comma: bool) -> _Layout:
    notes: list[str] = []
    header = _header_row(rows, data_start, opts, decimal_comma)
    pre = _preamble(rows, data_start if header is None else header)
    unit_cols: dict[int, int] = {}
    if header is None:
        cols, unit_cols, fmt = _headerless(rows, data_start, pre, opts, decimal_comma)
    else:
        # The data start right under the column row: a glitch row inside the data (which can
        # make a later block the longest) must not cut the rows above it off.
        data_start = next(i for i in range(header + 1, data_start + 1)
                          if _numeric_count(rows[i], decimal_comma) >= 2)
        units = _units_row(rows, header, data_start)
        cols = []
        for i, cell in enumerate(rows[header]):
            col = split_name(cell)
            unit = col.unit
            if unit is None and units is not None and i < len(units) and units[i].strip():
                unit = units[i].strip().strip('"').strip("()[]").strip() or None
            cols.append(Column(i, col.name, col.key, unit, col.run))
        for i, col in enumerate(cols[:-1]):
            if cols[i + 1].key in UNIT_COLUMN_NAMES:
                unit_cols[i] = i + 1
        fmt = _guess_format(cols, pre, units is not None)

    first = rows[data_start]
    numeric = {i for i, cell in enumerate(first) if is_number(cell, decimal_comma)}
    timed = {i for i, cell in enumerate(first) if not math.isnan(parse_time_s(cell, decimal_comma))}
    taken: set[int] = set()
    force, others = _pick(cols, opts.force_col, FORCE_NAMES if header is not None else ("force",),
                          taken, numeric)
    if force is None:
        names = ", ".join(c.name for c in cols if c.name)
        raise ImportFormatError(f"cannot find the force column; give --force-col (columns: {names})")
    taken.add(force.index)
    if others:
        runs = [c.run or c.name for c in [force, *others]]
        notes.append(f"several force columns ({', '.join(runs)}): read {force.name!r}; "
                     f"give --force-col for another")
    disp, _ = _pick(cols, opts.disp_col, DISP_NAMES if header is not None else ("displacement",),
                    taken, numeric)
    time_col, _ = _pick(cols, opts.time_col, TIME_NAMES if header is not None else ("time",),
                        taken | ({disp.index} if disp else set()), timed)
    if force.run and disp is not None and disp.run != force.run:
        same = [c for c in cols if c.run == force.run and _matches(c.key, DISP_NAMES)[0]]
        disp = same[0] if same and opts.disp_col is None else disp
    if force.run and time_col is not None and time_col.run != force.run and opts.time_col is None:
        same = [c for c in cols if c.run == force.run and _matches(c.key, TIME_NAMES)[0]]
        time_col = same[0] if same else time_col
    if disp is None:
        names = ", ".join(c.name for c in cols if c.name)
        what = ("it has force and time but no displacement: a force-time recording"
                if time_col is not None else "it has no displacement column")
        raise ImportFormatError(f"{what} (columns: {names}); map one with --disp-col (and --disp-unit)")
    if disp.index == force.index:
        raise ImportFormatError("--force-col and --disp-col name the same column")
    taken.add(disp.index)
    contact = None
    if opts.contact_col is not None:
        contact, _ = _pick(cols, opts.contact_col, (), taken)
    elif header is not None:
        # A column with a force, length or time unit is a measurement, not a switch
        # ("Actuation force (gf)").
        measured = {c.index for c in cols if c.unit and known_unit(c.unit)}
        contact, _ = _pick(cols, None, CONTACT_NAMES,
                           taken | measured | ({time_col.index} if time_col else set()))
        if contact is not None:
            notes.append(f"contact channel from column {contact.name!r}")
    return _Layout(header, data_start, force, disp, time_col, contact, unit_cols, fmt, tuple(notes), pre)


def _guess_format(cols: Sequence[Column], pre: dict[str, list[str]], has_units_row: bool) -> str:
    """A label for the run's provenance; the reading does not depend on it."""
    keys = [c.key for c in cols]
    if "no." in keys and any(k in UNIT_COLUMN_NAMES for k in keys):
        return "imada-force-recorder"
    if any(c.run for c in cols):
        return "vernier"
    if "reading" in keys and any(c.unit for c in cols):
        return "mark-10"
    if any("results table" in k for k in pre) or (has_units_row and "extension" in " ".join(keys)):
        return "bluehill"
    if any(k in ("distance", "distance_mm") for k in keys) and any(
            c.unit and unit_key(c.unit) in ("g", "kg") for c in cols):
        return "texture-analyser"
    if has_units_row:
        return "csv-units-row"
    return "csv" if not pre else "csv-with-preamble"


# --------------------------------------------------------------------------------------------
# values


def _scale(unit: str | None, table: dict[str, float], what: str, option: str) -> float:
    if unit is None:
        raise ImportFormatError(f"cannot tell the {what} unit; give {option} ({', '.join(sorted(table))})")
    key = unit_key(unit)
    if key not in table:
        raise ImportFormatError(f"unknown {what} unit {unit!r}; known: {', '.join(sorted(table))}")
    return table[key]


def _contact(cell: str) -> float:
    """A contact cell as 1.0 / 0.0 (words) or its number (a level, thresholded later)."""
    text = cell.strip().strip('"').strip().lower()
    if text in CONTACT_ON:
        return 1.0
    if text in CONTACT_OFF:
        return 0.0
    try:
        return float(text.replace(",", "."))
    except ValueError:
        raise ImportFormatError(f"contact value {cell.strip()!r} is not 0/1, ON/OFF or true/false") from None


def _contact_states(levels: np.ndarray, notes: list[str]) -> np.ndarray:
    """0/1 per sample: as written when the column holds only 0 and 1, else a voltage-like
    level cut halfway between its lowest and highest value."""
    if np.all((levels == 0) | (levels == 1)):
        return levels.astype("u1")
    lo, hi = float(levels.min()), float(levels.max())
    cut = (lo + hi) / 2
    notes.append(f"contact column holds levels {lo:g}..{hi:g}: closed above {cut:g}")
    return (levels > cut).astype("u1")


def _active_high(states: np.ndarray, disp_mm: np.ndarray, notes: list[str]) -> np.ndarray:
    """Contact as 1 = closed: a switch read through a pull-up reads 1 at rest and 0 when
    pressed, so when it is mostly 1 near rest and mostly 0 near the bottom it is inverted."""
    lo, hi = float(np.min(disp_mm)), float(np.max(disp_mm))
    if hi <= lo:
        return states
    near_rest = disp_mm <= lo + 0.1 * (hi - lo)
    near_bottom = disp_mm >= hi - 0.1 * (hi - lo)
    if states[near_rest].mean() > 0.5 and states[near_bottom].mean() < 0.5:
        notes.append("contact reads 1 at rest and 0 pressed (active low): inverted")
        return (1 - states).astype("u1")
    return states


def _mostly_negative(values: np.ndarray) -> bool:
    lo, hi = float(np.min(values)), float(np.max(values))
    return lo < 0 and hi < 0.2 * abs(lo)


def _rate_from_preamble(pre: dict[str, list[str]]) -> float | None:
    """Samples per second from a summary line: ``Sampling rate,100,Hz`` or
    ``RECORDING RATE = 0.0005`` (an interval in s, as Imada writes it)."""
    for key, values in pre.items():
        if not values or not any(w in key for w in ("rate", "interval", "sampling", "period")):
            continue
        try:
            value, glued = parse_number(values[0])
        except ValueError:
            continue
        unit = (glued or (values[1] if len(values) > 1 else "")).strip().lower()
        if value <= 0:
            continue
        if unit in ("hz", "sps", "/s") or "hz" in key:
            return value
        if unit in TIME_UNITS_S:
            return 1.0 / (value * TIME_UNITS_S[unit])
        if "interval" in key or "period" in key or value < 1:
            return 1.0 / value
        return value
    return None


def _even_times(time_s: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Times spread evenly when the column's resolution is coarser than the sampling (a clock
    column that repeats each second); None when the times are fine as they are."""
    steps = np.diff(time_s)
    if steps.size == 0 or np.mean(steps == 0) < 0.3:
        return None
    positive = steps[steps > 0]
    resolution = float(np.min(positive)) if positive.size else 1.0
    dt = (time_s[-1] - time_s[0] + resolution) / time_s.size
    return time_s[0] + dt * np.arange(time_s.size), resolution


def parse_fd_csv(path: str | Path, opts: ImportOptions = ImportOptions()) -> ImportedData:
    """Parse an FD export into station units (see the module docstring)."""
    path = Path(path)
    text, encoding = read_text(path)
    lines = text.splitlines()
    delim = sniff_delimiter(lines)
    rows, line_nos = _rows(text, delim)
    decimal_comma = uses_decimal_comma(rows, delim)
    try:
        data_start = _data_start(rows, decimal_comma)
        lay = _layout(rows, data_start, opts, decimal_comma)
    except ImportFormatError as exc:
        raise ImportFormatError(f"{path.name}: {exc}") from None
    notes = list(lay.notes)
    pre = lay.preamble

    def static_unit(col: Column | None, option: str | None) -> str | None:
        if col is None:
            return None
        return option or col.unit

    f_unit = static_unit(lay.force, opts.force_unit)
    d_unit = static_unit(lay.disp, opts.disp_unit)
    t_unit = static_unit(lay.time, opts.time_unit)
    try:
        f_scale = _scale(f_unit, FORCE_UNITS_N, "force", "--force-unit") if f_unit else None
        d_scale = _scale(d_unit, DISP_UNITS_MM, "displacement", "--disp-unit") if d_unit else None
    except ImportFormatError as exc:
        raise ImportFormatError(f"{path.name}: {exc}") from None
    t_scale = 1.0
    if t_unit and unit_key(t_unit) in TIME_UNITS_S:
        t_scale = TIME_UNITS_S[unit_key(t_unit)]
    elif t_unit and opts.time_unit is None:
        # Time only orders the samples; an unknown unit must not stop an FD import.
        notes.append(f"time unit {t_unit!r} not understood: clock times and numbers read as s")
    if lay.time is not None and t_unit is None and lay.time.key.endswith("ms"):
        t_scale = 1e-3
    fi, di = lay.force.index, lay.disp.index
    ti = lay.time.index if lay.time is not None else None
    ci = lay.contact.index if lay.contact is not None else None
    fu, du = lay.unit_cols.get(fi), lay.unit_cols.get(di)

    force, disp, times, contact = [], [], [], []
    units_seen: dict[str, set[str]] = {"force": set(), "displacement": set()}
    skipped: list[int] = []
    body = range(lay.data_start, len(rows))
    for r in body:
        row = rows[r]
        if not any(cell.strip() for cell in row):
            continue
        line = line_nos[r]
        try:
            f, f_glued = parse_number(row[fi], decimal_comma)
            d, d_glued = parse_number(row[di], decimal_comma)
        except (ValueError, IndexError):
            skipped.append(line)
            continue
        try:
            fs = f_scale
            if fs is None:
                unit = row[fu] if fu is not None and fu < len(row) and row[fu].strip() else f_glued
                fs = _scale(unit, FORCE_UNITS_N, "force", "--force-unit")
                units_seen["force"].add(str(unit))
            ds = d_scale
            if ds is None:
                unit = row[du] if du is not None and du < len(row) and row[du].strip() else d_glued
                ds = _scale(unit, DISP_UNITS_MM, "displacement", "--disp-unit")
                units_seen["displacement"].add(str(unit))
            c = _contact(row[ci]) if ci is not None and ci < len(row) else 0
        except ImportFormatError as exc:
            raise ImportFormatError(f"{path.name}, line {line}: {exc}") from None
        if not (math.isfinite(f) and math.isfinite(d)):
            skipped.append(line)
            continue
        t = parse_time_s(row[ti], decimal_comma) * t_scale if ti is not None and ti < len(row) else math.nan
        force.append(f * fs)
        disp.append(d * ds)
        times.append(t)
        contact.append(c)
    if len(force) < 2:
        where = f" (first unreadable: line {skipped[0]})" if skipped else ""
        raise ImportFormatError(f"{path.name}: fewer than 2 rows of force and displacement numbers{where}")
    if len(skipped) > max(5, 0.2 * (len(force) + len(skipped))):
        raise ImportFormatError(
            f"{path.name}, line {skipped[0]}: {len(skipped)} of {len(force) + len(skipped)} data rows "
            f"have no number in the force ({lay.force.name!r}) or displacement ({lay.disp.name!r}) column")

    force_n = np.asarray(force)
    disp_mm = np.asarray(disp)
    sign = {"force": "as in file", "displacement": "as in file"}
    if opts.auto_sign:
        if _mostly_negative(force_n):
            force_n = -force_n
            sign["force"] = "flipped"
            notes.append("force sign flipped (compression negative in the file)")
        if _mostly_negative(disp_mm - disp_mm[0]):
            sign["displacement"] = "flipped"
            if abs(disp_mm[0]) <= 0.05 * float(np.ptp(disp_mm)):
                disp_mm = -disp_mm
                notes.append("displacement sign flipped (pressing negative in the file)")
            else:  # an absolute position that falls while pressing: travel from the start
                start_mm = float(disp_mm[0])
                disp_mm = start_mm - disp_mm
                notes.append(f"displacement flipped and measured from the first sample "
                             f"({start_mm:g} mm in the file; it falls while pressing)")
    time_s = _times(np.asarray(times), lay.time, pre, opts, notes)
    split = split_strokes(disp_mm)
    contact_states = None
    if ci is not None:
        contact_states = _active_high(_contact_states(np.asarray(contact, dtype=float), notes),
                                      disp_mm, notes)

    def described(col: Column | None, unit: str | None, seen: set[str] | None = None) -> dict | None:
        if col is None:
            return None
        shown = unit if unit else (", ".join(sorted(seen)) if seen else None)
        return {"column": col.name, "number": col.index + 1, "unit": shown}

    columns = {
        "force": described(lay.force, f_unit, units_seen["force"]),
        "displacement": described(lay.disp, d_unit, units_seen["displacement"]),
        "time": described(lay.time, t_unit or ("s" if lay.time else None)),
        "contact": described(lay.contact, None),
    }
    return ImportedData(
        time_s=time_s, force_n=force_n, disp_mm=disp_mm,
        contact=contact_states,
        direction=split.direction, stroke=split.stroke, cycles=split.cycles,
        source_format=lay.fmt,
        header_lines=tuple(lines[:line_nos[lay.header] if lay.header is not None
                                 else line_nos[data_start] - 1][-40:]),
        notes=tuple(notes), skipped_rows=len(skipped), encoding=encoding, delimiter=delim,
        decimal_comma=decimal_comma, columns=columns, sign=sign,
    )


def _times(times: np.ndarray, col: Column | None, pre: dict[str, list[str]],
           opts: ImportOptions, notes: list[str]) -> np.ndarray:
    """Time from the file's column when it is readable and never runs backwards; otherwise the
    row number at the file's stated rate (or ``opts.rate_sps``)."""
    if col is not None and times.size and np.all(np.isfinite(times)):
        back = np.diff(times) < -43200  # a clock time passing midnight
        if back.any():
            times = times + 86400.0 * np.concatenate(([0], np.cumsum(back)))
    if col is not None and times.size and np.all(np.isfinite(times)) and np.all(np.diff(times) >= 0):
        even = _even_times(times)
        if even is not None:
            spread, resolution = even
            notes.append(f"time column resolution {resolution:g} s is coarser than the sampling: "
                         f"times spread evenly ({1e3 * (spread[1] - spread[0]):.3g} ms per row)")
            times = spread
        return times - times[0]
    rate = _rate_from_preamble(pre)
    basis = "the file's stated rate" if rate else "--rate"
    rate = rate or opts.rate_sps
    why = "no time column" if col is None else f"time column {col.name!r} unreadable or not increasing"
    notes.append(f"{why}: time is the row number at {rate:g} rows/s ({basis})")
    return np.arange(times.size) / rate


# --------------------------------------------------------------------------------------------
# storing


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
    """Parse ``path`` and store it as a new run (never overwriting one); returns its path.

    The run's ``source`` is ``import:<format>:<file name>``; ``extra["import"]`` keeps the
    file's SHA-256, encoding, the columns and units read, sign flips and other notes.
    """
    from station.storage.writer import RunWriter

    path = Path(path)
    data = parse_fd_csv(path, opts)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    extra = {
        "import": {
            "file": path.name, "sha256": digest, "format": data.source_format,
            "encoding": data.encoding, "delimiter": data.delimiter,
            "decimal_comma": data.decimal_comma, "columns": data.columns, "sign": data.sign,
            "header_lines": list(data.header_lines), "notes": list(data.notes),
            "skipped_rows": data.skipped_rows, "options": asdict(opts),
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
