"""Hostile text is inert (station.textsafe): escaped in terminals, neutral in spreadsheets,
never an option-looking file name. The whole path is in tests/reports/test_hostile_text.py."""

from station.storage.paths import run_stem, safe_id
from station.textsafe import csv_cell, printable


def test_control_characters_are_shown_escaped():
    assert printable("A\x1b[2Jb") == "A\\x1b[2Jb"
    assert printable("x\x1b]0;owned\x07y") == "x\\x1b]0;owned\\x07y"
    assert printable("two\nlines\r\tz") == "two\\nlines\\r\\tz"
    assert printable("c1 \x9b31m") == "c1 \\x9b31m"
    assert printable("rtl \u202eevil\u2028") == "rtl \\u202eevil\\u2028"
    assert printable("A-bumps Ø 5 µm ✓") == "A-bumps Ø 5 µm ✓"  # printable text untouched
    assert printable(3) == "3"
    for text in ("\x00", "\x7f", "a\x1bb\nc"):
        assert printable(text).isprintable()


def test_formula_cells_are_neutralised_numbers_are_not():
    for text in ("=HYPERLINK(\"http://x\",\"y\")", "+1", "-2+3", "@SUM(A1)", "\tx", "\rx"):
        assert csv_cell(text) == "'" + text
    assert csv_cell("A-bumps") == "A-bumps"
    assert csv_cell(-1.5) == -1.5 and csv_cell(0) == 0 and csv_cell("") == ""


def test_cleaned_names_never_start_with_a_dash():
    assert safe_id("-rf") == "rf"
    assert safe_id("--help") == "help"
    assert safe_id("-") == "unnamed"
    assert safe_id("-._-x") == "x"
    assert not run_stem("--cut", 1, "20261212T000000Z").startswith("-")
    assert safe_id("A-bumps") == "A-bumps"
