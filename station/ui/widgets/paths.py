"""Paths as a narrow pane can show them: shortened whole, never wrapped in mid-name."""

from __future__ import annotations

from pathlib import Path


def short_path(path: str | Path, max_chars: int = 40) -> str:
    """``path`` relative to the working folder when inside it, ``~`` for the home folder,
    then, if still longer than ``max_chars``, its first folder and as many of its last
    parts as fit, joined by ``…`` (the file name is always kept whole)."""
    path = Path(path)
    text = str(path)
    for base, prefix in ((Path.cwd(), ""), (Path.home(), "~/")):
        try:
            rel = path.resolve().relative_to(base.resolve())
        except (ValueError, OSError):
            continue
        text = prefix + str(rel) if str(rel) != "." else (prefix.rstrip("/") or ".")
        break
    if len(text) <= max_chars:
        return text
    parts = Path(text).parts
    head = parts[0] if parts[0] != "/" else "/" + (parts[1] if len(parts) > 1 else "")
    tail: list[str] = [parts[-1]]
    for part in reversed(parts[1:-1]):
        candidate = "/".join([part, *tail])
        if len(head) + len("/…/") + len(candidate) > max_chars:
            break
        tail.insert(0, part)
    joined = "/".join(tail)
    return joined if head == tail[0] else f"{head.rstrip('/')}/…/{joined}"
