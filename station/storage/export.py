"""Per-run CSV export: a names row, a units row, then one row per sample."""

from __future__ import annotations

import csv
import errno
import io
import os
import shutil
from pathlib import Path
from typing import TextIO

from station.errors import StorageError
from station.storage import layout
from station.storage.reader import load_run

#: column -> (CSV header, units row entry)
CSV_COLUMNS = {name: (ds, units or "") for name, _, ds, units in layout.COLUMNS}


def write_csv(run_path: str | Path, out: TextIO) -> int:
    """Write the run's samples as CSV to ``out``; returns the number of rows."""
    return _write_rows(load_run(run_path), out)


def _write_rows(run, out: TextIO) -> int:
    names = list(layout.COLUMN_NAMES)
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([CSV_COLUMNS[n][0] for n in names])
    writer.writerow([CSV_COLUMNS[n][1] for n in names])
    buf = io.StringIO()
    run.data.to_csv(buf, header=False, index=False, float_format="%.6g", lineterminator="\n")
    out.write(buf.getvalue())
    return len(run.data)


def export_csv(run_path: str | Path, out_path: str | Path | None = None, *, overwrite: bool = False) -> Path:
    """Export beside the run (``<run>.csv``) or to ``out_path``; never overwrites unless asked.

    The run is read first and the CSV written to a hidden temporary file that is then linked
    to its name, so a file that is not a run, or a failed write, leaves no CSV behind.
    """
    run_path = Path(run_path)
    target = Path(out_path) if out_path else run_path.with_suffix(".csv")
    if target.exists() and not overwrite:
        raise StorageError(f"{target} exists; choose another --out (nothing was overwritten)")
    run = load_run(run_path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            _write_rows(run, fh)
        if overwrite:
            os.replace(tmp, target)
        else:
            _link_exclusive(tmp, target)
    except FileExistsError as exc:
        raise StorageError(f"{target} exists; choose another --out (nothing was overwritten)") from exc
    except OSError as exc:
        raise StorageError(f"cannot write {target}: {exc.strerror or exc}") from exc
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:  # a read-only folder refuses even this; the write's error is the one to tell
            pass
    return target


def _link_exclusive(tmp: Path, target: Path) -> None:
    """Give ``tmp`` the name ``target`` unless that exists (FileExistsError)."""
    try:
        os.link(tmp, target)
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
            raise
        # no hard links here (a FAT-formatted USB stick): create exclusively and copy
        with open(target, "xb") as out, open(tmp, "rb") as src:
            shutil.copyfileobj(src, out)
