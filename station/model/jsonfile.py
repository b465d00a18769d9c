"""Reading a JSON file that a user supplies (profiles, spring tables, limits): any bytes,
any nesting, a clear :class:`~station.errors.StationError` naming the file, never a crash."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any


def load_json(path: str | os.PathLike[str], *, what: str, error: type[Exception]) -> Any:
    """The JSON document in ``path``; ``error("<what> <path>: <why>")`` when it is not one.

    Covers an unreadable file, bytes that are not UTF-8, text that is not JSON and nesting
    deeper than Python's parser recurses (``RecursionError``: e.g. 200,000 ``[``).
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror or exc}") from exc
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {path} is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{what} {path} is not valid JSON ({exc.msg}, line {exc.lineno})") from None
    except RecursionError:
        raise error(f"{what} {path} is nested too deeply to be a {what}") from None
