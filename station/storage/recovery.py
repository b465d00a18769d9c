"""``recover``: finalize run files whose writer died (kill -9, power loss, crash).

Such a file is intact up to its last flush but HDF5 still marks it "open for write". Recovery
copies it into a fresh, compact file (:func:`station.storage.compact.copy_compact`), marks it ``incomplete`` with a
reason and the wire statistics of the last flush, and atomically replaces the original. A file
whose writer is still alive (it holds a lock on the file) is left alone.
"""

from __future__ import annotations

import fcntl
import os
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

import h5py
import numpy as np

from station.errors import StationError, StorageError
from station.storage import layout
from station.storage.compact import copy_compact
from station.storage.listing import run_files
from station.storage.reader import is_open_for_write, load_run, open_run_file
from station.storage.writer import utc_now_iso


@dataclass(frozen=True)
class RecoveredRun:
    """What ``recover`` did with one file: ``action`` is recovered, in-use, removed, failed
    (recovery was tried and did not work) or unreadable (not a run file, or damaged: left as is)."""

    path: Path
    action: str
    detail: str


def recover(folder: str | Path) -> list[RecoveredRun]:
    """Finalize every run under ``folder`` left open by a dead writer; report each one."""
    root = Path(folder)
    if not root.exists():
        raise StorageError(f"no such folder: {root}")
    leftovers = sorted(root.rglob(".*.h5.part")) + sorted(root.rglob(".*.h5.*.pack"))
    results = [_remove_partial(p) for p in leftovers]
    for path in run_files(root):
        if is_open_for_write(path):
            results.append(recover_file(path))
            continue
        try:
            load_run(path)  # every part read: damage anywhere is named, not called closed
        except StationError as exc:
            results.append(RecoveredRun(path, "unreadable", str(exc)))
    return [r for r in results if r is not None]


def recover_file(path: Path) -> RecoveredRun:
    """Recover one run file (see the module docstring)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return RecoveredRun(path, "in-use", "still being written by a running acquisition")
        try:
            n = _rewrite_closed(path)
        except (StationError, OSError) as exc:
            return RecoveredRun(path, "failed", str(exc))
        except Exception as exc:  # noqa: BLE001 - h5py's errors on a full disk vary; the original is untouched
            return RecoveredRun(path, "failed", f"{type(exc).__name__}: {exc}")
        return RecoveredRun(path, "recovered", f"marked incomplete, {n} samples kept")
    finally:
        os.close(fd)


def _rewrite_closed(path: Path) -> int:
    tmp = path.with_name(f".{path.name}.recover")
    tmp.unlink(missing_ok=True)
    try:
        return _copy_closed(path, tmp)
    finally:
        tmp.unlink(missing_ok=True)  # a failed copy (a full disk) must not stay behind


def _copy_closed(path: Path, tmp: Path) -> int:
    with open_run_file(path) as src, h5py.File(tmp, "w", libver="latest") as dst:
        n = copy_compact(src, dst)  # equal lengths even if the kill came between two columns
        data = dst[layout.DATA]
        attrs = dst[layout.ENTRY].attrs
        if not str(attrs.get("end_time", "")):
            last_s = float(data["time"][n - 1]) if n else 0.0
            attrs["status"] = "incomplete"
            attrs["status_reason"] = (
                f"the program stopped before closing the run; recovered with {n} samples"
            )
            attrs["end_time"] = _end_time(str(attrs.get("start_time", "")), last_s)
            attrs["cycles"] = np.int64(count_cycles(data["stroke"][:n], data["direction"][:n]))
            if layout.WIRE_LOG in dst and dst[layout.WIRE_LOG].shape[0]:
                last = dst[layout.WIRE_LOG][-1]
                for name in layout.WIRE_FIELDS:
                    attrs[f"wire_{name}"] = np.int64(last[name])
                    data.attrs[f"wire_{name}"] = np.int64(last[name])
        attrs["n_samples"] = np.int64(n)
        attrs.create("recovered_time", utc_now_iso(), dtype=h5py.string_dtype("utf-8"))
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return n


def count_cycles(stroke: np.ndarray, direction: np.ndarray) -> int:
    """Complete press + release cycles in stored rows, by the rule of
    :class:`station.acquire.segment.Segmenter`: a release stroke right after a press stroke
    (the writer only stores the count when a run closes, so a crashed run needs this)."""
    moving = direction != 0
    numbers, first = np.unique(stroke[moving], return_index=True)
    kinds = direction[moving][first]
    follows = (numbers[1:] == numbers[:-1] + 1) & (kinds[:-1] == 1) & (kinds[1:] == -1)
    return int(np.count_nonzero(follows & (numbers[:-1] > 0)))


def _end_time(start_time: str, last_s: float) -> str:
    """Start time plus the last sample's time: the best estimate of when data stopped."""
    try:
        start = datetime.fromisoformat(start_time)
    except ValueError:
        return utc_now_iso()
    return (start + timedelta(seconds=last_s)).isoformat(timespec="milliseconds")


def _remove_partial(path: Path) -> RecoveredRun | None:
    """A ``.part`` file is a run file that died during creation: it never held samples; a
    ``.pack`` file is a compact copy that died before it replaced its (intact) original."""
    fd = os.open(path, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return None  # being created right now
        path.unlink(missing_ok=True)
        what = "half-created file without samples" if path.suffix == ".part" else \
            "half-written compact copy (the run itself is intact)"
        return RecoveredRun(path, "removed", what)
    finally:
        os.close(fd)
