"""Per-run CSV export: a names row, a units row, then one row per sample."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import TextIO

from station.errors import StorageError
from station.storage import layout
from station.storage.reader import load_run

#: column -> (CSV header, units row entry)
CSV_COLUMNS = {name: (ds, units or "") for name, _, ds, units in layout.COLUMNS}


def write_csv(run_path: str | Path, out: TextIO) -> int:
    """Write the run's samples as CSV to ``out``; returns the number of rows."""
    run = load_run(run_path)
    names = list(layout.COLUMN_NAMES)
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([CSV_COLUMNS[n][0] for n in names])
    writer.writerow([CSV_COLUMNS[n][1] for n in names])
    buf = io.StringIO()
    run.data.to_csv(buf, header=False, index=False, float_format="%.6g", lineterminator="\n")
    out.write(buf.getvalue())
    return len(run.data)


def export_csv(run_path: str | Path, out_path: str | Path | None = None, *, overwrite: bool = False) -> Path:
    """Export beside the run (``<run>.csv``) or to ``out_path``; never overwrites unless asked."""
    run_path = Path(run_path)
    target = Path(out_path) if out_path else run_path.with_suffix(".csv")
    mode = "w" if overwrite else "x"
    try:
        with open(target, mode, newline="", encoding="utf-8") as fh:
            write_csv(run_path, fh)
    except FileExistsError as exc:
        raise StorageError(f"{target} exists; choose another --out (nothing was overwritten)") from exc
    except OSError as exc:
        raise StorageError(f"cannot write {target}: {exc.strerror or exc}") from exc
    return target
