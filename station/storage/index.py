"""A summary index of the run files under a folder, so listing an archive need not open them all.

``.station-index.json`` beside the runs (in the listed folder) holds, per run file (by its path
relative to that folder), the file's size, mtime and inode and the :class:`RunInfo` read from it.
A file is read again whenever any of those differ, so a changed file is never shown with stale
values. The index is only a cache: a missing, damaged or foreign index is ignored and rebuilt,
and deleting it loses nothing. Unreadable files are cached like the others (a damaged file that
is rewritten or repaired changes its stat and is read again). An entry is trusted only if the file had not been
modified for ``SETTLE_S`` before it was read (like git's "racy" index entries): a file changed
within the file system's timestamp granularity of the read could otherwise keep its size and
mtime with new contents. The index is written to a temporary file and renamed over the old
one, so concurrent listers and writers never see a half-written index (the last rename wins).
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Callable, Iterable

INDEX_NAME = ".station-index.json"
INDEX_FORMAT = "station-run-index v1"
#: A file modified less than this before it was read is re-read next time, s.
SETTLE_S = 2.0


def _fields(info_type: type) -> list[str]:
    return [f.name for f in dataclasses.fields(info_type) if f.name != "path"]


def _stat_key(st: os.stat_result) -> list[int]:
    return [st.st_size, st.st_mtime_ns, st.st_ino]


def load_index(root: Path, info_type: type) -> dict[str, dict]:
    """The entries of ``root``'s index ({} when missing, damaged or of another format)."""
    try:
        data = json.loads((root / INDEX_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return {}
    if not isinstance(data, dict) or data.get("format") != INDEX_FORMAT or data.get("fields") != _fields(info_type):
        return {}
    entries = data.get("entries")
    return entries if isinstance(entries, dict) else {}


def save_index(root: Path, entries: dict[str, dict], info_type: type) -> bool:
    """Write the index atomically; False (and nothing changed) when the folder is not writable."""
    payload = {"format": INDEX_FORMAT, "fields": _fields(info_type), "entries": entries}
    try:
        fd, tmp = tempfile.mkstemp(prefix=INDEX_NAME + ".", suffix=".tmp", dir=root)
    except OSError:
        return False
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(payload, separators=(",", ":")))  # dumps: the C encoder
        os.chmod(tmp, 0o644)  # mkstemp makes it private; other users list the runs too
        os.replace(tmp, root / INDEX_NAME)
        return True
    except OSError:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        return False


def indexed_infos(root: Path, paths: Iterable[Path], read: Callable[[Path], object], info_type: type) -> list:
    """``read(path)`` for every path under ``root``, from the index where it is still valid.

    Updates the index when anything was read or removed. ``read`` returns an ``info_type``
    dataclass (for a file that cannot be read, one that says so).
    """
    names = _fields(info_type)
    entries = load_index(root, info_type)
    fresh: dict[str, dict] = {}
    out = []
    changed = False
    prefix = str(root) + os.sep if str(root) != "." else ""
    for path in paths:
        text = str(path)
        rel = text[len(prefix):] if prefix and text.startswith(prefix) else path.relative_to(root).as_posix()
        if os.sep != "/":
            rel = rel.replace(os.sep, "/")
        try:
            st = path.stat()
        except OSError:
            changed = True
            continue  # removed while listing
        key = _stat_key(st)
        entry = entries.get(rel)
        if entry is not None and entry.get("stat") == key:
            try:
                info = info_type(path=path, **{k: v for k, v in zip(names, entry["info"])})
            except (TypeError, KeyError):
                info = None
            if info is not None:
                out.append(info)
                fresh[rel] = entry
                continue
        read_at_ns = time.time_ns()
        info = read(path)
        out.append(info)
        try:
            after = path.stat()
        except OSError:
            continue
        settled = read_at_ns - after.st_mtime_ns >= SETTLE_S * 1e9
        if _stat_key(after) == key and settled:
            fresh[rel] = {"stat": key, "info": [getattr(info, k) for k in names]}
            changed = True
    if changed or fresh.keys() != entries.keys():
        save_index(root, fresh, info_type)
    return out
