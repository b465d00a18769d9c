"""Text from users and files made inert: in terminals, in spreadsheets, in file names.

A sample ID, a note or a file name comes from a user, or from a run file anyone could have
written. Printed raw, ``\\x1b[2J`` clears the terminal, an OSC sequence retitles it and a
newline breaks a table; written raw to a CSV, ``=HYPERLINK(...)`` becomes a live formula in
a spreadsheet. Every caller (cli, reports, ui) passes such text through here; it sits beside
:mod:`station.errors`, outside the layers, so each of them may import it.
"""

from __future__ import annotations

import unicodedata
from typing import Any

#: Characters that do not draw but steer: bidirectional overrides and isolates, which can
#: make a terminal or table show text in another order than it is stored.
_BIDI = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}

#: First characters a spreadsheet reads as a formula (OWASP "CSV injection"), plus tab and
#: carriage return, which some spreadsheets strip before looking.
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def _escape_char(ch: str) -> str:
    if ch in _NAMED:
        return _NAMED[ch]
    if ch in _BIDI or unicodedata.category(ch) in ("Cc", "Zl", "Zp"):
        code = ord(ch)
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"
    return ch


def printable(text: Any) -> str:
    """``text`` for a terminal: control characters shown escaped (``\\x1b``, ``\\n``).

    Printable text, including non-ASCII letters, is unchanged, so the result is one line
    that draws exactly the characters it holds.
    """
    text = str(text)
    if text.isprintable():
        return text
    return "".join(_escape_char(ch) for ch in text)


def csv_cell(value: Any) -> Any:
    """A CSV cell a spreadsheet will not run: text starting like a formula gets a ``'``.

    Numbers stay numbers (``-1.5`` is data, not a formula); only text is prefixed.
    """
    if isinstance(value, str) and value.startswith(_FORMULA_START):
        return "'" + value
    return value
