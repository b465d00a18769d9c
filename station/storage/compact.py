"""Compacting a closed run file: the live file's uncompressed columns copied, compressed.

A live recording writes uncompressed chunks in place (see ``docs/storage.md``: a compressed
chunk cannot be rewritten in place, and rewriting it at every flush left ~20x the data in
dead space). Once the file is closed, nothing appends any more, so the writer and
``station recover`` copy it into a fresh file whose columns are gzip + shuffle compressed in
large chunks with a Fletcher-32 checksum each (so damaged data is detected, not read as
numbers), and atomically replace the original.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import h5py
from station.storage import layout

#: Rows per chunk of a closed file's columns (compressed: a partial last chunk costs little).
PACKED_CHUNK_ROWS = 16384


def copy_compact(src: h5py.File, dst: h5py.File) -> int:
    """Copy the run in ``src`` into the empty ``dst``, columns compressed and cut to the
    same length (a kill can land between two columns' appends); returns that length."""
    for key, value in src.attrs.items():
        dst.attrs[key] = value
    entry = src[layout.ENTRY]
    out = dst.create_group(layout.ENTRY)
    for key, value in entry.attrs.items():
        out.attrs[key] = value
    for name, obj in entry.items():
        if name != "data":
            src.copy(obj, out, name=name)
    data = entry["data"]
    packed = out.create_group("data")
    for key, value in data.attrs.items():
        packed.attrs[key] = value
    columns = [ds for ds in layout.DATASET_OF.values() if ds in data]
    n = min((data[ds].shape[0] for ds in columns), default=0)
    for name, obj in data.items():
        if name not in columns:
            src.copy(obj, packed, name=name)
            continue
        ds = packed.create_dataset(
            name, data=obj[:n], maxshape=(None,), chunks=(max(1, min(n, PACKED_CHUNK_ROWS)),),
            compression="gzip", compression_opts=4, shuffle=True, fletcher32=True,
        )
        for key, value in obj.attrs.items():
            ds.attrs[key] = value
    return n


def compact_in_place(path: Path) -> int:
    """Replace the closed run file ``path`` by its compact copy (atomic); returns the rows.

    The copy is made as a hidden, locked ``.<name>.<pid>.pack`` beside it (``station recover``
    removes one left by a crash). Raises ``OSError``/h5py errors; the original is then untouched.
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.pack")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        with h5py.File(path, "r", locking=False) as src, h5py.File(tmp, "w", libver="latest", locking=False) as dst:
            n = copy_compact(src, dst)
        os.fsync(fd)
        os.chmod(tmp, os.stat(path).st_mode & 0o777)
        os.replace(tmp, path)
        return n
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    finally:
        os.close(fd)

