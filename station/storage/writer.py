"""RunWriter: one HDF5 run file, appended while acquiring, crash-safe by SWMR.

The file is created complete (every group, dataset and attribute the layout names), then
switched to SWMR mode; from then on the writer only appends rows and rewrites attribute
values. It hands its rows to the OS at least every ``flush_interval_s`` (20 ms) and fsyncs
at least every ``fsync_interval_s`` (0.4 s). A process killed at any moment leaves a file
that opens (with ``swmr=True``; :func:`station.storage.reader.open_run_file` does that for
you) holding every row up to the last flush. Live columns are uncompressed and written in
place; the closed file is compacted (:mod:`station.storage.compact`). Free space is checked
after every flush against ``min_free_bytes`` plus :data:`RESERVE_BYTES`, the room the last
flush and the close need, so a full disk stops the run with every row written and HDF5
never meets ``ENOSPC``. See ``docs/storage.md``.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import shutil
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Mapping

import h5py
import numpy as np

from station import __version__
from station.errors import StorageError
from station.storage import layout
from station.storage.paths import batch_dir, run_stem, safe_id, utc_stamp

IN_PROGRESS_REASON = "run in progress, or the program stopped before closing the file"
#: Below this much free space the writer stops the run cleanly (bytes).
DEFAULT_MIN_FREE_BYTES = 16 * 1024 * 1024
#: Kept free on top of ``min_free_bytes`` (also when that is 0): a new live chunk for every
#: column twice over, plus room for the events, the wire log and the metadata the close
#: rewrites. The run stops when less is free, so the final rows, the stop event and the
#: status always fit.
RESERVE_BYTES = 2 * layout.LIVE_CHUNK_ROWS * layout.ROW_DTYPE.itemsize + 128 * 1024
#: Room a new, empty run file takes.
_NEW_FILE_BYTES = 64 * 1024
#: Rows a stopping writer (disk full) still takes: what arrives between the stop and the end.
_ROWS_AFTER_FULL = layout.LIVE_CHUNK_ROWS


def utc_now_iso() -> str:
    """Now as ISO 8601 UTC with milliseconds."""
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def to_jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON data: objects with ``to_dict()`` are converted."""
    if obj is None:
        return None
    if hasattr(obj, "to_dict"):
        return obj.to_dict()
    return obj


def _json(obj: Any) -> str:
    data = to_jsonable(obj)
    return "" if data is None else json.dumps(data, sort_keys=True, default=_json_default)


def _json_default(obj: Any) -> Any:
    if hasattr(obj, "to_dict"):
        return obj.to_dict()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def _profile_points(profile: Any, mechanism: Any) -> tuple[np.ndarray | None, str]:
    source = profile
    if source is None and mechanism is not None:
        source = getattr(mechanism, "left", None)
    if source is None:
        return None, ""
    points = getattr(source, "array", None)
    if points is None:
        points = np.asarray(getattr(source, "points", source), dtype="f8")
    return np.asarray(points, dtype="f8").reshape(-1, 2), str(getattr(source, "name", "profile"))


class RunWriter:
    """Writes one run file. Create with :meth:`create`; use as a context manager or call
    :meth:`close` with the run's status.

    Rows are :data:`station.storage.layout.ROW_DTYPE` structured arrays. They are buffered
    in memory only until the next flush, so memory does not grow with run length.
    """

    def __init__(
        self,
        path: Path,
        h5: h5py.File,
        lock_fd: int,
        *,
        flush_interval_s: float,
        fsync_interval_s: float,
        min_free_bytes: int,
        durable: bool,
        compact: bool,
        clock: Callable[[], float],
    ) -> None:
        self._path = path
        self._h5 = h5
        self._lock_fd = lock_fd
        self._entry = h5[layout.ENTRY]
        self._data = {name: h5[layout.DATA][ds] for name, ds in layout.DATASET_OF.items()}
        self._events = h5[layout.EVENTS]
        self._wire_log = h5[layout.WIRE_LOG]
        self._pending: list[np.ndarray] = []
        self._pending_rows = 0
        self._pending_events: list[tuple[float, int, str, str]] = []
        self._wire: dict[str, int] = {name: 0 for name in layout.WIRE_FIELDS}
        self._wire_dirty = False
        self._n_rows = 0
        self._flush_interval_s = flush_interval_s
        self._fsync_interval_s = fsync_interval_s
        self._stop_below = max(0, min_free_bytes) + RESERVE_BYTES
        self._durable = durable
        self._compact = compact
        self._clock = clock
        self._t0 = clock()
        self._last_flush = self._last_fsync = self._t0
        self._closed = False
        #: why the file cannot be written any more (an I/O error): the run is failed
        self._broken: str | None = None
        #: why the run must stop (the disk is nearly full): the last rows still fit
        self._full: str | None = None
        self._rows_at_full = 0
        self._status = "incomplete"
        self._status_reason = IN_PROGRESS_REASON

    # -- creation ---------------------------------------------------------------------------

    @classmethod
    def create(
        cls,
        runs_dir: str | Path,
        *,
        sample: str,
        batch: str = "default",
        cut: int = 1,
        operator: str = "",
        mechanism: Any = None,
        rig: str = "mechanism",
        spring: Mapping[str, Any] | None = None,
        calibration: Any = None,
        firmware: Any = None,
        source: str = "rig",
        profile: Any = None,
        extra: Mapping[str, Any] | None = None,
        has_contact: bool = True,
        flush_interval_s: float = 0.02,
        fsync_interval_s: float = 0.4,
        min_free_bytes: int = DEFAULT_MIN_FREE_BYTES,
        durable: bool = True,
        compact: bool = True,
        clock: Callable[[], float] = time.monotonic,
    ) -> "RunWriter":
        """Create ``runs_dir/<batch>/<sample>_cut<N>_<UTC stamp>.h5`` and open it for appending.

        Never overwrites: if the name exists a ``-2``, ``-3``... suffix is added. Raises
        :class:`StorageError` (with the reason) when the folder cannot be written.
        """
        folder = batch_dir(runs_dir, batch)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StorageError(f"cannot create the run folder {folder}: {exc.strerror or exc}") from exc
        if not os.access(folder, os.W_OK):
            raise StorageError(f"the run folder {folder} is not writable")
        _check_free_space(folder, max(0, min_free_bytes) + RESERVE_BYTES + _NEW_FILE_BYTES)
        stem = run_stem(sample, cut, utc_stamp())
        part = folder / f".{stem}.{os.getpid()}.h5.part"
        try:
            # A small chunk cache, written out whole by every h5.flush(), so each flush hands
            # the rows to the OS; the live columns are uncompressed 1024-row chunks.
            h5 = h5py.File(part, "x", libver="latest", rdcc_nbytes=256 * 1024, rdcc_w0=1.0)
        except (OSError, FileExistsError) as exc:
            raise StorageError(f"cannot create a run file in {folder}: {_reason(exc)}") from exc
        lock_fd = -1
        try:
            _build(
                h5,
                sample=sample, batch=safe_id(batch, fallback="default"), cut=cut,
                operator=operator, mechanism=mechanism, rig=rig, spring=spring,
                calibration=calibration, firmware=firmware, source=source,
                profile=profile, extra=extra, has_contact=has_contact,
            )
            h5.swmr_mode = True
            # Our own shared lock marks the file as being written: `station recover` leaves
            # alone any file whose lock it cannot take. The kernel drops it if we are killed.
            lock_fd = os.open(part, os.O_RDONLY)
            fcntl.flock(lock_fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            final = _link_unique(part, folder, stem)
            os.unlink(part)
        except Exception as exc:
            h5.close()
            if lock_fd >= 0:
                os.close(lock_fd)
            part.unlink(missing_ok=True)
            if isinstance(exc, StorageError):
                raise
            raise StorageError(f"cannot create a run file in {folder}: {_reason(exc)}") from exc
        writer = cls(
            final, h5, lock_fd, flush_interval_s=flush_interval_s,
            fsync_interval_s=fsync_interval_s, min_free_bytes=min_free_bytes,
            durable=durable, compact=compact, clock=clock,
        )
        return writer

    # -- state ------------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The run file's path."""
        return self._path

    @property
    def n_samples(self) -> int:
        """Rows appended so far (written or pending)."""
        return self._n_rows + self._pending_rows

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def status(self) -> str:
        """The status stored by :meth:`close` (``incomplete`` before)."""
        return self._status

    @property
    def status_reason(self) -> str:
        """The reason stored by :meth:`close`."""
        return self._status_reason

    @property
    def stopping(self) -> str | None:
        """Why the run must stop (disk nearly full, or a write failed), or None."""
        return self._broken or self._full

    # -- appending --------------------------------------------------------------------------

    def append(self, block: np.ndarray) -> None:
        """Append rows (:data:`~station.storage.layout.ROW_DTYPE`); flushes when one is due.

        Raises :class:`StorageError` when the file cannot be written (an I/O error) or the
        disk is nearly full (every row appended so far is written first). After that a
        stopping run still takes the rows that arrive until it is closed (up to
        :data:`~station.storage.layout.LIVE_CHUNK_ROWS`).
        """
        self._check_usable()
        if block.dtype != layout.ROW_DTYPE:
            raise TypeError(f"append() takes ROW_DTYPE rows, not {block.dtype}")
        if self._full is not None and self.n_samples + len(block) > self._rows_at_full + _ROWS_AFTER_FULL:
            raise StorageError(f"{self._full}; no more rows are taken")
        if len(block):
            self._pending.append(block.copy() if block.base is not None else block)
            self._pending_rows += len(block)
        if self._full is None:
            self.flush_if_due()

    def add_event(self, kind: str, detail: str = "", *, time_s: float = math.nan, seq: int = -1) -> None:
        """Record an event (``reconnect``, ``reset``, ``gap``, ``stop``...); stored at the next flush."""
        self._check_usable()
        self._pending_events.append((time_s, seq, kind[:16], detail[:240]))

    def update_wire(self, stats: Mapping[str, int]) -> None:
        """Set the wire statistics (cumulative counts; keys of ``layout.WIRE_FIELDS``)."""
        for name in layout.WIRE_FIELDS:
            if name in stats and int(stats[name]) != self._wire[name]:
                self._wire[name] = int(stats[name])
                self._wire_dirty = True

    def flush_if_due(self) -> bool:
        """Flush if ``flush_interval_s`` has passed since the last flush; True if it did."""
        if self._clock() - self._last_flush >= self._flush_interval_s:
            self.flush()
            return True
        return False

    def flush(self, *, durable: bool | None = None) -> None:
        """Write every pending row, event and wire count and hand them to the OS; fsync if
        ``fsync_interval_s`` has passed (or ``durable=True``). Then check the free space:
        below ``min_free_bytes`` + :data:`RESERVE_BYTES` it raises :class:`StorageError`
        ("disk full"), with everything written; the run should stop and close."""
        self._check_usable()
        now = self._clock()
        if self._pending_rows or self._pending_events or self._wire_dirty:
            try:
                self._check_room_for_pending()
                self._write_pending()
                self._write_events()
                self._write_wire()
                # No attribute is touched here: while readers may be attached (SWMR) only
                # datasets grow; n_samples and the wire counts are written once, at close.
                self._h5.flush()
            except StorageError as exc:
                self._broken = str(exc)
                raise
            except Exception as exc:
                self._broken = f"cannot write {self._path.name}: {_reason(exc)}"
                raise StorageError(self._broken) from exc
        self._last_flush = now
        due = now - self._last_fsync >= self._fsync_interval_s
        if durable or (durable is None and due):
            if self._durable:
                try:
                    os.fsync(self._lock_fd)
                except OSError as exc:
                    self._broken = f"cannot write {self._path.name}: {_reason(exc)}"
                    raise StorageError(self._broken) from exc
            self._last_fsync = now
        if self._full is None:
            free = _free_bytes(self._path.parent)
            if free is not None and free < self._stop_below:
                self._full = _disk_full_message(self._path.parent, free, self._stop_below)
                self._rows_at_full = self.n_samples
                raise StorageError(self._full)

    def _check_room_for_pending(self) -> None:
        """Refuse (before writing anything) a flush whose new chunks would eat the reserve:
        only a caller appending a huge block at once can meet this."""
        chunk = layout.LIVE_CHUNK_ROWS
        new_chunks = -(-(self._n_rows + self._pending_rows) // chunk) - (-(-self._n_rows // chunk))
        needed = new_chunks * chunk * layout.ROW_DTYPE.itemsize
        if needed <= RESERVE_BYTES // 2:
            return
        free = _free_bytes(self._path.parent)
        if free is not None and free - needed < RESERVE_BYTES:
            raise StorageError(
                f"disk full: {self._pending_rows} rows need {needed / 1e6:.1f} MB, "
                f"{free / 1e6:.1f} MB free in {self._path.parent}")

    # -- closing ----------------------------------------------------------------------------

    def close(self, status: str = "ok", reason: str = "", *, cycles: int | None = None) -> None:
        """Flush, write ``status``/``status_reason``/``end_time`` and close the file.

        A run whose storage failed or filled the disk is stored ``failed`` whatever
        ``status`` says, with the storage reason first and the caller's reason after it.
        When the file cannot take even the status it keeps ``incomplete`` for
        ``station recover``. A closed file is then compacted (when there is room).
        """
        if self._closed:
            return
        if status not in layout.STATUSES:
            raise ValueError(f"status must be one of {layout.STATUSES}, not {status!r}")
        stored = False
        try:
            if self._broken is None:
                try:
                    self.flush(durable=True)
                except StorageError:
                    pass  # self._full or self._broken says why
            problem = self._broken or self._full
            if problem is not None:
                status = "failed"
                if problem not in reason:
                    reason = f"{problem}; {reason}" if reason else problem
            self._status, self._status_reason = status, reason
            try:
                attrs = self._entry.attrs
                attrs["status"] = status
                attrs["status_reason"] = reason
                attrs["end_time"] = utc_now_iso()
                attrs["n_samples"] = self._n_rows
                if cycles is not None:
                    attrs["cycles"] = int(cycles)
                data_attrs = self._h5[layout.DATA].attrs
                for name, value in self._wire.items():
                    attrs[f"wire_{name}"] = value
                    data_attrs[f"wire_{name}"] = value  # beside the data too, for viewers
                self._h5.flush()
                if self._durable:
                    os.fsync(self._lock_fd)
                stored = True
            except Exception:  # noqa: BLE001 - the file stays incomplete for recover
                self._status, self._status_reason = "incomplete", IN_PROGRESS_REASON
        finally:
            self._closed = True
            try:
                self._h5.close()
            except Exception:  # noqa: BLE001 - a full disk can fail the close too
                stored = False
            try:
                if stored and self._compact:
                    self._compact_file()
            finally:
                os.close(self._lock_fd)

    def _compact_file(self) -> None:
        """Replace the closed file by its compressed copy, if the copy cannot eat the reserve
        (it is never larger than the live file). A failed copy leaves the live file as is."""
        free = _free_bytes(self._path.parent)
        if free is None or free - self._path.stat().st_size < self._stop_below:
            return
        from station.storage.compact import compact_in_place

        try:
            compact_in_place(self._path)
        except Exception:  # noqa: BLE001 - the uncompressed file is complete and closed
            pass

    def __enter__(self) -> "RunWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc is None:
            self.close("ok")
        elif isinstance(exc, KeyboardInterrupt):
            self.close("aborted", "interrupted")
        else:
            self.close("failed", str(exc) or type(exc).__name__)

    # -- internals --------------------------------------------------------------------------

    def _check_usable(self) -> None:
        if self._closed:
            raise StorageError(f"run file {self._path.name} is already closed")
        if self._broken is not None:
            raise StorageError(self._broken)

    def _write_pending(self) -> None:
        if not self._pending_rows:
            return
        rows = self._pending[0] if len(self._pending) == 1 else np.concatenate(self._pending)
        start, stop = self._n_rows, self._n_rows + len(rows)
        for name, ds in self._data.items():
            ds.resize((stop,))
            ds[start:stop] = rows[name]
        self._n_rows = stop
        self._pending.clear()
        self._pending_rows = 0

    def _write_events(self) -> None:
        if not self._pending_events:
            return
        rows = np.array(
            [(t, s, k.encode("utf-8", "replace")[:16], d.encode("utf-8", "replace")[:240])
             for t, s, k, d in self._pending_events],
            dtype=layout.EVENT_DTYPE,
        )
        n = self._events.shape[0]
        self._events.resize((n + len(rows),))
        self._events[n:] = rows
        self._pending_events.clear()

    def _write_wire(self) -> None:
        if not self._wire_dirty:
            return
        row = np.zeros(1, dtype=layout.WIRE_DTYPE)
        row["time_s"] = self._clock() - self._t0
        for name, value in self._wire.items():
            row[name] = value
        n = self._wire_log.shape[0]
        self._wire_log.resize((n + 1,))
        self._wire_log[n:] = row
        self._wire_dirty = False


def _build(h5: h5py.File, *, sample, batch, cut, operator, mechanism, rig, spring,
           calibration, firmware, source, profile, extra, has_contact) -> None:
    """Create every group, dataset and attribute of the layout (before SWMR starts)."""
    h5.attrs["schema"] = layout.SCHEMA
    h5.attrs["schema_version"] = np.int64(layout.SCHEMA_VERSION)
    h5.attrs["NX_class"] = "NXroot"
    h5.attrs["default"] = "entry"
    entry = h5.create_group(layout.ENTRY)
    entry.attrs["NX_class"] = "NXentry"
    entry.attrs["default"] = "data"
    values = {
        "sample": str(sample), "batch": batch, "operator": str(operator),
        "start_time": utc_now_iso(), "end_time": "", "status": "incomplete",
        "status_reason": IN_PROGRESS_REASON, "rig": str(rig), "source": str(source),
        "station_version": __version__, "note": "", "mechanism": _json(mechanism),
        "spring": _json(spring), "calibration": _json(calibration),
        "firmware": _json(firmware), "profile_name": "", "extra": _json(extra or {}),
    }
    points, name = _profile_points(profile, mechanism)
    values["profile_name"] = name
    str_type = h5py.string_dtype("utf-8")
    for key in layout.ENTRY_STR_ATTRS:
        entry.attrs.create(key, values[key], dtype=str_type)
    for key in layout.ENTRY_INT_ATTRS:
        entry.attrs[key] = np.int64(cut if key == "cut" else 0)
    if points is not None:
        ds = entry.create_dataset("profile", data=points)
        ds.attrs["units"] = "mm"
        ds.attrs["columns"] = "u_mm,s_mm"
        ds.attrs["name"] = name
    data = entry.create_group("data")
    data.attrs["NX_class"] = "NXdata"
    data.attrs["signal"] = "force"
    data.attrs["axes"] = "displacement"
    data.attrs["displacement_indices"] = np.int64(0)
    data.attrs["raw_counts"] = np.int64(0 if source.startswith("import") else 1)
    data.attrs["has_contact"] = np.int64(bool(has_contact))
    for name in layout.WIRE_FIELDS:
        data.attrs[f"wire_{name}"] = np.int64(0)
    for name, dtype, ds_name, units in layout.COLUMNS:
        ds = data.create_dataset(
            ds_name, shape=(0,), maxshape=(None,), dtype=dtype,
            chunks=(layout.LIVE_CHUNK_ROWS,),
        )
        if units:
            ds.attrs["units"] = units
        ds.attrs["column"] = name
    for path, dtype in ((layout.EVENTS, layout.EVENT_DTYPE), (layout.WIRE_LOG, layout.WIRE_DTYPE)):
        h5.create_dataset(path, shape=(0,), maxshape=(None,), dtype=dtype, chunks=(256,))
    h5.flush()


def _link_unique(part: Path, folder: Path, stem: str) -> Path:
    """Hard-link ``part`` to the first free ``stem[-k].h5``: atomic, never overwrites."""
    for k in range(1, 1000):
        candidate = folder / (f"{stem}.h5" if k == 1 else f"{stem}-{k}.h5")
        try:
            os.link(part, candidate)
            return candidate
        except FileExistsError:
            continue
    raise StorageError(f"too many runs named {stem} in {folder}")


def _free_bytes(folder: Path) -> int | None:
    try:
        return shutil.disk_usage(folder).free
    except OSError:
        return None


def _disk_full_message(folder: Path, free: int, stop_below: int) -> str:
    return (f"disk full: {free / 1e6:.2f} MB free in {folder} "
            f"(the station stops below {stop_below / 1e6:.2f} MB)")


def _check_free_space(folder: Path, min_free_bytes: int) -> None:
    free = _free_bytes(folder)
    if free is not None and free < min_free_bytes:
        raise StorageError(_disk_full_message(folder, free, min_free_bytes))


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__
