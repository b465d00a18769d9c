"""The run file layout: schema name and version, dataset names, dtypes and units.

One place defines what a run file holds, so the writer, the reader, recovery and the
importers agree. ``docs/storage.md`` documents the same layout for people.
"""

from __future__ import annotations

import numpy as np

SCHEMA = "station-run"
#: Integer schema version of the files this code writes. Readers accept every version in
#: :data:`READABLE_VERSIONS`; a test loads a committed file of each from ``tests/data/``.
SCHEMA_VERSION = 1
READABLE_VERSIONS = (1,)

ENTRY = "entry"
DATA = "entry/data"
EVENTS = "entry/events"
WIRE_LOG = "entry/wire_log"
PROFILE = "entry/profile"

#: One row of run data, as the writer's ``append`` takes it and the reader returns it.
#: (column, numpy dtype, dataset name under /entry/data, units or None)
COLUMNS: tuple[tuple[str, str, str, str | None], ...] = (
    ("time_s", "f8", "time", "s"),
    ("seq", "i8", "seq", None),
    ("force_n", "f8", "force", "N"),
    ("disp_mm", "f8", "displacement", "mm"),
    ("raw_force", "i2", "raw_force", "counts"),
    ("raw_displacement", "i2", "raw_displacement", "counts"),
    ("raw_supply", "i2", "raw_supply", "counts"),
    ("stroke", "i4", "stroke", None),
    ("direction", "i1", "direction", None),
    ("contact", "u1", "contact", None),
)

ROW_DTYPE = np.dtype([(name, dtype) for name, dtype, _, _ in COLUMNS])
DATASET_OF = {name: ds for name, _, ds, _ in COLUMNS}
COLUMN_NAMES = tuple(name for name, _, _, _ in COLUMNS)

#: Events recorded during a run (reconnects, resets, gaps, stop reasons).
EVENT_DTYPE = np.dtype([("time_s", "f8"), ("seq", "i8"), ("kind", "S16"), ("detail", "S240")])

#: Wire statistics, one row per flush in which they changed; the last row is the latest.
WIRE_FIELDS = ("frames", "corrupt", "garbage_bytes", "missing", "gaps", "resets", "reconnects")
WIRE_DTYPE = np.dtype([("time_s", "f8")] + [(name, "i8") for name in WIRE_FIELDS])

STATUSES = ("ok", "aborted", "failed", "incomplete")

#: /entry attributes that exist from creation and change only by value (SWMR allows
#: rewriting an attribute's value; see docs/storage.md).
ENTRY_STR_ATTRS = (
    "sample", "batch", "operator", "start_time", "end_time", "status", "status_reason",
    "rig", "source", "station_version", "note", "mechanism", "spring", "calibration",
    "firmware", "profile_name", "extra",
)
ENTRY_INT_ATTRS = ("cut", "flagged", "n_samples", "cycles") + tuple(
    f"wire_{name}" for name in WIRE_FIELDS
)

#: Rows per chunk of a live recording's columns: uncompressed, so each flush writes only its
#: new rows in place; small, so the last, partly filled chunk costs little (see docs/storage.md).
LIVE_CHUNK_ROWS = 1024


def empty_rows(n: int = 0) -> np.ndarray:
    """A zeroed block of ``n`` run rows (:data:`ROW_DTYPE`)."""
    return np.zeros(n, dtype=ROW_DTYPE)
