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
(:mod:`station.storage.import_strokes`; a hold at the bottom stays with the press). Forces or
displacements that are mostly negative (compression reported negative) are flipped so that
pressing is positive, and the run says so.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from station.errors import ImportFormatError
from station.storage import layout
from station.storage.import_layout import (
    Column,
    ImportOptions,
    Layout,
    data_block_start,
    find_layout,
    split_name,
    table_rows,
)
from station.storage.import_strokes import split_strokes
from station.storage.import_text import (
    DISP_UNITS_MM,
    FORCE_UNITS_N,
    TIME_UNITS_S,
    decode,
    parse_number,
    parse_time_s,
    sniff_delimiter,
    unit_key,
    uses_decimal_comma,
)

__all__ = ["ImportOptions", "ImportedData", "import_file", "parse_fd_csv", "split_name", "to_rows"]

CONTACT_ON = ("1", "true", "on", "yes", "closed", "close", "x", "h", "high", "make", "made")
CONTACT_OFF = ("0", "false", "off", "no", "open", "", "l", "low", "break", "-", "--")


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


@dataclass(frozen=True)
class _Values:
    """The numbers read from the data rows, in N, mm and s (time NaN where unreadable)."""

    force_n: np.ndarray
    disp_mm: np.ndarray
    time_s: np.ndarray
    contact: np.ndarray
    skipped: tuple[int, ...]
    """Line numbers of data rows without a force or displacement number."""
    units_seen: dict
    """Per-row units met, for the provenance: {"force": {...}, "displacement": {...}}."""
    ragged: int = 0
    """Rows whose force and displacement cells are both empty (a longer run beside this one)."""


def _blank(row: list[str], index: int) -> bool:
    return index >= len(row) or not row[index].strip()


def _read_values(rows: list[list[str]], line_nos: list[int], lay: Layout, scales: dict,
                 decimal_comma: bool, name: str) -> _Values:
    """Force, displacement, time and contact from every data row. A row without a force or a
    displacement number is skipped and counted; a bad unit or contact value is an error naming
    its line."""
    fi, di = lay.force.index, lay.disp.index
    ti = lay.time.index if lay.time is not None else None
    ci = lay.contact.index if lay.contact is not None else None
    fu, du = lay.unit_cols.get(fi), lay.unit_cols.get(di)
    force, disp, times, contact = [], [], [], []
    units_seen: dict[str, set[str]] = {"force": set(), "displacement": set()}
    skipped: list[int] = []
    ragged = 0

    def row_scale(row, unit_col, glued, fixed, table, what, option):
        if fixed is not None:
            return fixed
        unit = row[unit_col] if unit_col is not None and unit_col < len(row) and row[unit_col].strip() else glued
        units_seen[what].add(str(unit))
        return _scale(unit, table, what, option)

    for r in range(lay.data_start, len(rows)):
        row = rows[r]
        if not any(cell.strip() for cell in row):
            continue
        line = line_nos[r]
        if _blank(row, fi) and _blank(row, di):
            ragged += 1  # past the end of this run; another run side by side goes on
            continue
        try:
            f, f_glued = parse_number(row[fi], decimal_comma)
            d, d_glued = parse_number(row[di], decimal_comma)
        except (ValueError, IndexError):
            skipped.append(line)
            continue
        if not (math.isfinite(f) and math.isfinite(d)):
            skipped.append(line)
            continue
        try:
            fs = row_scale(row, fu, f_glued, scales["force"], FORCE_UNITS_N, "force", "--force-unit")
            ds = row_scale(row, du, d_glued, scales["disp"], DISP_UNITS_MM, "displacement", "--disp-unit")
            c = _contact(row[ci]) if ci is not None and ci < len(row) else 0.0
        except ImportFormatError as exc:
            raise ImportFormatError(f"{name}, line {line}: {exc}") from None
        t = parse_time_s(row[ti], decimal_comma) * scales["time"] if ti is not None and ti < len(row) else math.nan
        force.append(f * fs)
        disp.append(d * ds)
        times.append(t)
        contact.append(c)
    if len(force) < 2:
        where = f" (first unreadable: line {skipped[0]})" if skipped else ""
        raise ImportFormatError(f"{name}: fewer than 2 rows of force and displacement numbers{where}")
    if len(skipped) > max(5, 0.2 * (len(force) + len(skipped))):
        raise ImportFormatError(
            f"{name}, line {skipped[0]}: {len(skipped)} of {len(force) + len(skipped)} data rows "
            f"have no number in the force ({lay.force.name!r}) or displacement ({lay.disp.name!r}) column")
    return _Values(np.asarray(force), np.asarray(disp), np.asarray(times), np.asarray(contact),
                   tuple(skipped), units_seen, ragged)


def _press_positive(force_n: np.ndarray, disp_mm: np.ndarray, notes: list[str]
                    ) -> tuple[np.ndarray, np.ndarray, dict]:
    """Force and displacement with pressing positive, and what was done to each."""
    sign = {"force": "as in file", "displacement": "as in file"}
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
    return force_n, disp_mm, sign


def _time_scale(unit: str | None, given: bool, notes: list[str]) -> float:
    """Seconds per unit of the time column (1 when it gives none)."""
    if unit and unit_key(unit) in TIME_UNITS_S:
        return TIME_UNITS_S[unit_key(unit)]
    if unit and not given:
        # Time only orders the samples; an unknown unit must not stop an FD import.
        notes.append(f"time unit {unit!r} not understood: clock times and numbers read as s")
    return 1.0


def parse_fd_csv(path: str | Path, opts: ImportOptions = ImportOptions()) -> ImportedData:
    """Parse an FD export into station units (see the module docstring)."""
    path = Path(path)
    text, encoding = read_text(path)
    lines = text.splitlines()
    delim = sniff_delimiter(lines)
    try:
        rows, line_nos = table_rows(text, delim)
    except ImportFormatError as exc:
        raise ImportFormatError(f"{path}: {exc}") from None
    decimal_comma = uses_decimal_comma(rows, delim)
    try:
        lay = find_layout(rows, data_block_start(rows, decimal_comma), opts, decimal_comma)
        f_unit = opts.force_unit or lay.force.unit
        d_unit = opts.disp_unit or lay.disp.unit
        scales = {
            "force": _scale(f_unit, FORCE_UNITS_N, "force", "--force-unit") if f_unit else None,
            "disp": _scale(d_unit, DISP_UNITS_MM, "displacement", "--disp-unit") if d_unit else None,
        }
    except ImportFormatError as exc:
        raise ImportFormatError(f"{path.name}: {exc}") from None
    notes = list(lay.notes)
    t_unit = (opts.time_unit or lay.time.unit) if lay.time is not None else None
    scales["time"] = _time_scale(t_unit, opts.time_unit is not None, notes)
    values = _read_values(rows, line_nos, lay, scales, decimal_comma, path.name)
    force_n, disp_mm = values.force_n, values.disp_mm
    if values.ragged:
        notes.append(f"{values.ragged} rows after this run's last sample (a longer run beside it) ignored")
    if np.ptp(disp_mm) == 0:
        raise ImportFormatError(
            f"{path.name}: the displacement ({lay.disp.name!r}) never changes ({disp_mm[0]:g} mm): "
            f"a force-time recording without a stand's travel; map another column with --disp-col")
    sign = {"force": "as in file", "displacement": "as in file"}
    if opts.auto_sign:
        force_n, disp_mm, sign = _press_positive(force_n, disp_mm, notes)
    time_s = _times(values.time_s, lay.time, lay.preamble, opts, notes)
    split = split_strokes(disp_mm)
    contact = None
    if lay.contact is not None:
        contact = _active_high(_contact_states(values.contact.astype(float), notes), disp_mm, notes)

    def described(col: Column | None, unit: str | None, seen: set[str] | None = None) -> dict | None:
        if col is None:
            return None
        shown = unit if unit else (", ".join(sorted(seen)) if seen else None)
        return {"column": col.name, "number": col.index + 1, "unit": shown}

    columns = {
        "force": described(lay.force, f_unit, values.units_seen["force"]),
        "displacement": described(lay.disp, d_unit, values.units_seen["displacement"]),
        "time": described(lay.time, t_unit or ("s" if lay.time else None)),
        "contact": described(lay.contact, None),
    }
    header_end = line_nos[lay.header] if lay.header is not None else line_nos[lay.data_start] - 1
    return ImportedData(
        time_s=time_s, force_n=force_n, disp_mm=disp_mm, contact=contact,
        direction=split.direction, stroke=split.stroke, cycles=split.cycles,
        source_format=lay.fmt, header_lines=tuple(lines[:header_end][-40:]),
        notes=tuple(notes), skipped_rows=len(values.skipped), encoding=encoding, delimiter=delim,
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
