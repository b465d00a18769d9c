"""Run file names: sanitized IDs, one folder per batch, never an existing path."""

from __future__ import annotations

import re
from datetime import datetime, timezone
from pathlib import Path

from station.errors import StorageError

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
MAX_ID_CHARS = 64


def safe_id(text: str, *, fallback: str = "unnamed") -> str:
    """``text`` reduced to a file-name-safe ID that cannot leave its folder.

    Only letters, digits, ``.``, ``_`` and ``-`` survive (runs of anything else become
    one ``_``); leading dots are dropped so ``..`` and hidden names cannot appear, and leading
    dashes so a name is never read as an option by a command it is passed to.
    """
    cleaned = _UNSAFE.sub("_", str(text)).lstrip("._-")[:MAX_ID_CHARS].rstrip("_")
    return cleaned or fallback


def utc_stamp(moment: datetime | None = None) -> str:
    """Compact UTC stamp for file names, e.g. ``20261212T013000Z``."""
    moment = moment or datetime.now(timezone.utc)
    return moment.astimezone(timezone.utc).strftime("%Y%m%dT%H%M%SZ")


def run_stem(sample: str, cut: int, stamp: str) -> str:
    """``<sample>_cut<N>_<stamp>``: the name of a run without its folder or suffix."""
    return f"{safe_id(sample)}_cut{int(cut)}_{stamp}"


def batch_dir(runs_dir: str | Path, batch: str) -> Path:
    """``runs_dir/<batch>``; the batch name is sanitized like a sample ID."""
    root = Path(runs_dir)
    folder = root / safe_id(batch, fallback="default")
    if folder.resolve().parent != root.resolve():  # belt and braces: safe_id already ensures it
        raise StorageError(f"batch folder {folder} escapes {root}")
    return folder
