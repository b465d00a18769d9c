"""HDF5 run files: writing while acquiring, reading, listing, recovery, export and import.

The public API (layout in ``docs/storage.md``)::

    RunWriter.create(runs_dir, sample=..., ...) -> RunWriter   # append(rows), close(status)
    load_run(path) -> Run              # frozen: path, meta, mechanism, spring, data
    load_dataframe(path) -> DataFrame  # Run.data with the metadata in .attrs
    list_runs(folder) -> list[RunInfo]
    recover(folder) -> list[RecoveredRun]
    set_run_note(path, note, flagged)
"""

from __future__ import annotations

from typing import Any

_EXPORTS = {
    "RunWriter": "station.storage.writer",
    "Run": "station.storage.reader",
    "load_run": "station.storage.reader",
    "load_dataframe": "station.storage.reader",
    "set_run_note": "station.storage.reader",
    "open_run_file": "station.storage.reader",
    "RunInfo": "station.storage.listing",
    "list_runs": "station.storage.listing",
    "recover": "station.storage.recovery",
    "ROW_DTYPE": "station.storage.layout",
    "empty_rows": "station.storage.layout",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Import lazily, so ``import station.storage`` does not load h5py and pandas."""
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'station.storage' has no attribute {name!r}")
