"""User text in the app: control characters escaped (:mod:`station.textsafe`), never markup.

A ``str`` given to a DataTable cell or a Static is read as Rich markup, so a sample ID such
as ``[red]x`` would restyle the screen (or ``[/]`` fail to render); these keep it literal.
"""

from __future__ import annotations

from typing import Any

from rich.markup import escape
from rich.text import Text

from station.textsafe import printable


def cell(text: Any) -> Text:
    """A table cell showing ``text`` literally."""
    return Text(printable(text))


def markup(text: Any) -> str:
    """``text`` to embed in a markup string, shown literally."""
    return escape(printable(text))
