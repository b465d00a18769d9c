"""Where the data are in an export: the block of samples, the column row, units rows and
summary lines, and which column holds force, displacement, time and contact.

Pure functions over the rows of cells; :mod:`station.storage.importers` reads the values.
"""

from __future__ import annotations

import csv
import math
import re
import unicodedata
from dataclasses import dataclass
from typing import Sequence

from station.errors import ImportFormatError
from station.storage.import_text import is_number, known_unit, parse_time_s, unit_key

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
#: Columns that derive from a measurement without being one (comparator verdicts, peaks): a
#: word of the name starting with one of these (``Max force``, ``Force judge``, not ``Nominal``).
_NOT_A_SIGNAL = ("judge", "peak", "max", "min", "unit", "判定", "ratio", "speed", "rate",
                 "stress", "strain", "energy", "work")

_UNIT_IN_NAME = re.compile(r"^(?P<name>.*?)\s*[\(\[](?P<unit>[^\)\]]*)[\)\]]\s*$")
_UNIT_AFTER = re.compile(r"^(?P<name>.+?)\s*(?:/|,|\s+in\s+)\s*(?P<unit>[^\s/,]+)\s*$", re.IGNORECASE)
_RUN_PREFIX = re.compile(r"^(?P<run>latest|run\s*\d+|data\s*set\s*\d+|set\s*\d+|trial\s*\d+)\s*[:|]\s*",
                         re.IGNORECASE)
_PREAMBLE_KV = re.compile(r"^\s*(?P<key>[^=:]+?)\s*[=:]\s*(?P<value>.*)$")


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
    #: Look for a contact column by name when ``contact_col`` is not given.
    find_contact: bool = True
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



def _split_spaces(line: str) -> list[str]:
    """A space-aligned line: words of a text line (a column row such as ``Time (s)   Force (N)``)
    are kept together when columns are two or more spaces apart."""
    wide = re.split(r"\s{2,}", line.strip())
    if len(wide) >= 2 and any(ch.isalpha() for ch in line):
        return wide
    return line.split()


def table_rows(text: str, delimiter: str) -> tuple[list[list[str]], list[int]]:
    """Cells of every row and the (1-based) line number each row starts on."""
    lines = text.splitlines()
    if delimiter == " ":
        return [_split_spaces(line) for line in lines], list(range(1, len(lines) + 1))
    reader = csv.reader(lines, delimiter=delimiter)
    rows, line_nos = [], []
    start = 1
    try:
        for row in reader:
            rows.append(row)
            line_nos.append(start)
            start = reader.line_num + 1
    except csv.Error as exc:  # e.g. a "cell" longer than the csv module's field limit
        raise ImportFormatError(f"not a table: line {start}: {exc}") from None
    return rows, line_nos


def _numeric_count(row: Sequence[str], decimal_comma: bool) -> int:
    return sum(1 for cell in row if cell.strip() and is_number(cell, decimal_comma))


def data_block_start(rows: list[list[str]], decimal_comma: bool) -> int:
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
    # NFKC: Japanese software writes full-width brackets and letters (荷重（Ｎ）).
    text = unicodedata.normalize("NFKC", cell).strip().strip('"').strip().lstrip("\ufeff")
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
    words = re.split(r"[\s_\-./():|]+", key)
    if any(w.startswith(bad) for w in words for bad in _NOT_A_SIGNAL if bad.isascii()) or any(
            bad in key for bad in _NOT_A_SIGNAL if not bad.isascii()):
        return (0, 0)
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
class Layout:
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


def find_layout(rows: list[list[str]], data_start: int, opts: ImportOptions,
                decimal_comma: bool) -> Layout:
    """Where the samples start and which columns hold force, displacement, time and contact
    (the user's columns first, else by name; several runs side by side: the first run's).
    Raises ImportFormatError naming what is missing and the option that maps it."""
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
    elif header is not None and opts.find_contact:
        # A column with a force, length or time unit is a measurement, not a switch
        # ("Actuation force (gf)").
        measured = {c.index for c in cols if c.unit and known_unit(c.unit)}
        contact, _ = _pick(cols, None, CONTACT_NAMES,
                           taken | measured | ({time_col.index} if time_col else set()))
        if contact is not None:
            notes.append(f"contact channel from column {contact.name!r}")
    return Layout(header, data_start, force, disp, time_col, contact, unit_cols, fmt, tuple(notes), pre)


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
