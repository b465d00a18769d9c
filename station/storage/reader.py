"""Reading run files: :func:`load_run`, :func:`load_dataframe`, notes and flags.

A file whose writer was killed is still marked "open for SWMR write" by HDF5; it is opened
read-only in SWMR mode, which is always possible (run ``station recover`` to finalize it).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import h5py
import numpy as np
import pandas as pd

from station.errors import RunFormatError, StorageError
from station.storage import layout
from station.storage.probe import check_readable

_JSON_ATTRS = ("mechanism", "spring", "calibration", "firmware", "extra")


@dataclass(frozen=True, eq=False)
class Run:
    """One run, loaded.

    ``data`` has one row per sample and the columns of :data:`layout.COLUMN_NAMES`:
    ``time_s`` (s from the first sample), ``seq`` (unwrapped sample number), ``force_n`` (N),
    ``disp_mm`` (mm), ``raw_force``/``raw_displacement``/``raw_supply`` (ADC counts),
    ``stroke`` (stroke number, 0 before the first), ``direction`` (+1 press, -1 release,
    0 rest) and ``contact`` (0/1).
    """

    path: Path
    meta: dict[str, Any]
    mechanism: Any  # station.model.mechanism.Mechanism | None
    spring: dict[str, Any] | None
    data: pd.DataFrame
    events: pd.DataFrame = field(default_factory=pd.DataFrame)
    profile_points: np.ndarray | None = None

    @property
    def status(self) -> str:
        return str(self.meta.get("status", ""))


@contextlib.contextmanager
def open_run_file(path: str | Path) -> Iterator[h5py.File]:
    """Open a run file read-only, in SWMR mode if its writer never closed it.

    Yields the ``h5py.File`` (see :func:`is_open_for_write` to tell which case it was).
    Raises :class:`RunFormatError` for a file that is not a station run or is damaged
    (named within ~2 s: see :mod:`station.storage.probe`).
    """
    path = Path(path)
    if not path.exists():
        raise StorageError(f"no such run file: {path}")
    if not being_written(path):
        check_readable(path)  # damage that makes HDF5 loop is found in a helper process
    h5 = _open_readonly(path)
    try:
        _check_schema(h5, path)
        yield h5
    except _DAMAGE as exc:
        raise RunFormatError(f"{path.name} is damaged or incomplete: {_short(exc)}") from exc
    finally:
        try:
            h5.close()
        except _DAMAGE:
            pass  # a damaged file can fail its close too; the error above says what is wrong


#: Ways to open a run read-only, tried in order: plain (a closed file); with HDF5's own
#: locking (a file this process is writing: HDF5 insists the flags match); SWMR (a file
#: whose writer is running elsewhere or was killed).
_OPEN_ATTEMPTS = ({"locking": False}, {}, {"swmr": True, "locking": False}, {"swmr": True})


#: What h5py raises on reading a damaged file: bad checksums and addresses surface as
#: OSError, RuntimeError ("Error iterating over attributes"), KeyError, ValueError...
_DAMAGE = (OSError, RuntimeError, KeyError, ValueError, TypeError, IndexError, UnicodeError)

#: A writer closing its file rewrites the end-of-file address just before the file reaches
#: it; a reader arriving in between sees "truncated file" for a few milliseconds.
_CLOSING_RETRIES = 20
_CLOSING_WAIT_S = 0.05


def _open_readonly(path: Path) -> h5py.File:
    for attempt in range(_CLOSING_RETRIES + 1):
        try:
            return _open_once(path)
        except RunFormatError as exc:
            if ("truncated file" not in str(exc.__cause__) or attempt == _CLOSING_RETRIES
                    or not being_written(path)):
                raise
            time.sleep(_CLOSING_WAIT_S)
    raise AssertionError("unreachable")  # pragma: no cover


def being_written(path: str | Path) -> bool:
    """True while a live writer holds its lock on the file (:class:`RunWriter` keeps a shared
    ``flock`` until it has closed it; the kernel drops it when the writer dies). Only then
    can a read fail because it raced an update: a file nobody writes that fails to read is
    damaged, and is reported at once instead of retried."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        os.close(fd)


def _open_once(path: Path) -> h5py.File:
    first: Exception | None = None
    for kwargs in _OPEN_ATTEMPTS:
        try:
            return h5py.File(path, "r", **kwargs)
        except _DAMAGE as exc:
            first = first or exc
            text = str(exc)
            if "open for write" not in text and "locking flag" not in text and "lock file" not in text:
                first = exc
                break  # not a locking matter: the file itself is bad (or being closed)
    raise RunFormatError(f"{path} is not a readable HDF5 file ({_short(first)})") from first


def is_open_for_write(path: str | Path) -> bool:
    """True if HDF5 still marks the file as open by a writer (running or killed)."""
    try:
        h5py.File(path, "r", locking=False).close()
        return False
    except _DAMAGE as exc:
        return "already open for write" in str(exc)


def read_meta(h5: h5py.File) -> dict[str, Any]:
    """The run's metadata: /entry attributes (JSON ones decoded) plus schema and wire stats."""
    entry = h5[layout.ENTRY]
    meta: dict[str, Any] = {k: _plain(v) for k, v in entry.attrs.items()}
    for key in _JSON_ATTRS:
        text = meta.get(key, "")
        try:
            meta[key] = json.loads(text) if text else None
        except (TypeError, ValueError) as exc:
            raise RunFormatError(f"{Path(h5.filename).name}: its {key!r} attribute is damaged "
                                 f"(not JSON: {exc})") from exc
    meta["schema"] = _plain(h5.attrs["schema"])
    meta["schema_version"] = int(h5.attrs["schema_version"])
    meta["n_samples"] = int(h5[layout.DATA]["time"].shape[0])
    meta["wire"] = _wire_stats(h5, meta)
    meta["raw_counts"] = bool(h5[layout.DATA].attrs.get("raw_counts", 1))
    meta["has_contact"] = bool(h5[layout.DATA].attrs.get("has_contact", 1))
    return meta


#: Messages of a read that raced a live writer's update (above all its close, which rewrites
#: the metadata): the same read a moment later succeeds.
_LIVE_RACE_TEXTS = ("synchronously read", "truncated file", "bad object header", "wrong B-tree")


def load_run(path: str | Path) -> Run:
    """Load a run file (any readable schema version), including one left open by a crash.

    A run being written by another process (SWMR) can be caught mid-update; such a read is
    retried for up to a second before it is reported as damaged.
    """
    path = Path(path)
    for attempt in range(_CLOSING_RETRIES + 1):
        try:
            return _load_once(path)
        except RunFormatError as exc:
            cause = str(exc.__cause__ or "")
            if (attempt == _CLOSING_RETRIES or not any(t in cause for t in _LIVE_RACE_TEXTS)
                    or not being_written(path)):
                raise
            time.sleep(_CLOSING_WAIT_S)
    raise AssertionError("unreachable")  # pragma: no cover


def _load_once(path: Path) -> Run:
    with open_run_file(path) as h5:
        meta = read_meta(h5)
        group = h5[layout.DATA]
        n = min(group[ds].shape[0] for ds in layout.DATASET_OF.values())
        data = pd.DataFrame(
            {name: group[ds][:n] for name, ds in layout.DATASET_OF.items()},
            columns=list(layout.COLUMN_NAMES),
        )
        events = _events(h5)
        points = h5[layout.PROFILE][()] if layout.PROFILE in h5 else None
    meta["open_for_write"] = is_open_for_write(path)
    return Run(
        path=path,
        meta=meta,
        mechanism=_mechanism(meta.get("mechanism")),
        spring=meta.get("spring"),
        data=data,
        events=events,
        profile_points=points,
    )


def load_dataframe(path: str | Path) -> pd.DataFrame:
    """A run as a pandas DataFrame (columns as :class:`Run.data`); metadata in ``df.attrs``.

    ``df.attrs`` holds the /entry metadata (``sample``, ``cut``, ``batch``, ``status``,
    ``calibration``, ``mechanism`` as a dict, ``spring``, ``wire`` ...) and ``path``.
    """
    run = load_run(path)
    df = run.data
    df.attrs = dict(run.meta, path=str(run.path))
    return df


def set_run_note(path: str | Path, note: str, flagged: bool | None = None) -> None:
    """Set a finished run's note (and its flag, when given) without touching its data."""
    path = Path(path)
    with open_run_file(path):
        pass  # validates the schema
    if is_open_for_write(path):
        raise StorageError(
            f"{path.name} is still open (being written, or left by a crash: run station recover)"
        )
    from station.storage.writer import utc_now_iso

    try:
        with h5py.File(path, "r+") as h5:
            attrs = h5[layout.ENTRY].attrs
            attrs.create("note", str(note), dtype=h5py.string_dtype("utf-8"))
            if flagged is not None:
                attrs["flagged"] = np.int64(bool(flagged))
            attrs.create("note_time", utc_now_iso(), dtype=h5py.string_dtype("utf-8"))
    except OSError as exc:
        raise StorageError(f"cannot update {path.name}: {_short(exc)}") from exc


def _check_schema(h5: h5py.File, path: Path) -> None:
    schema = _plain(h5.attrs.get("schema", ""))
    if schema != layout.SCHEMA:
        raise RunFormatError(f"{path.name} is not a station run (schema {schema!r})")
    version = int(h5.attrs.get("schema_version", -1))
    if version not in layout.READABLE_VERSIONS:
        raise RunFormatError(
            f"{path.name} has schema version {version}; this station reads "
            f"{', '.join(map(str, layout.READABLE_VERSIONS))}"
        )


def _wire_stats(h5: h5py.File, meta: dict[str, Any]) -> dict[str, int]:
    stats = {name: int(meta.get(f"wire_{name}", 0)) for name in layout.WIRE_FIELDS}
    if not meta.get("end_time") and layout.WIRE_LOG in h5 and h5[layout.WIRE_LOG].shape[0]:
        last = h5[layout.WIRE_LOG][-1]
        stats = {name: int(last[name]) for name in layout.WIRE_FIELDS}
    return stats


def _events(h5: h5py.File) -> pd.DataFrame:
    if layout.EVENTS not in h5:
        return pd.DataFrame(columns=["time_s", "seq", "kind", "detail"])
    rows = h5[layout.EVENTS][()]
    return pd.DataFrame(
        {
            "time_s": rows["time_s"],
            "seq": rows["seq"],
            "kind": [k.decode("utf-8", "replace") for k in rows["kind"]],
            "detail": [d.decode("utf-8", "replace") for d in rows["detail"]],
        }
    )


def _mechanism(data: Any) -> Any:
    if not data:
        return None
    try:
        from station.model.mechanism import Mechanism
    except ImportError:
        return None
    try:
        return Mechanism.from_dict(data)
    except Exception:  # noqa: BLE001 - an unreadable mechanism leaves the dict in meta
        return None


def _plain(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _short(exc: BaseException) -> str:
    text = str(exc)
    return text.split("(")[0].strip() or text
