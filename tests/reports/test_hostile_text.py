"""A hostile sample ID recorded through the real RunWriter stays inert on its way out:
`station runs` and `station show` print it escaped on one line, the report's CSVs hold it
neutralised for spreadsheets, and its file name does not start with a dash."""

import csv

import pytest
from report_runs import mechanism_batch

from station.cli import main

CLEAR = "\x1b[2J"
TITLE = "\x1b]0;owned\x07"
HOSTILE = f"=HYPERLINK(\"http://evil\",\"x\"){CLEAR}{TITLE}two\nlines"
ESCAPED = "\\x1b[2J\\x1b]0;owned\\x07two\\nlines"


@pytest.fixture
def hostile_batch(tmp_path):
    runs = tmp_path / "runs"
    paths = mechanism_batch(runs, batch="b1", samples=(HOSTILE, "-rf"), scales=(1.0, 0.99))
    return runs / "b1", paths


def _no_raw_controls(text):
    assert "\x1b" not in text and "\x07" not in text, repr(text)


def test_runs_prints_the_id_escaped_one_row_per_run(hostile_batch, capsys):
    folder, paths = hostile_batch
    assert main(["runs", str(folder)]) == 0
    out = capsys.readouterr().out
    _no_raw_controls(out)
    lines = out.splitlines()
    assert len(lines) == 2 + len(paths), out  # header, rule, one line per run
    assert sum(ESCAPED in line for line in lines) == 2, out
    assert all(not p.name.startswith("-") for p in paths), [p.name for p in paths]


def test_show_prints_the_id_escaped(hostile_batch, capsys):
    _, paths = hostile_batch
    hostile = next(p for p in paths if p.name.startswith("HYPERLINK"))
    assert main(["show", str(hostile), "--width", "60"]) == 0
    out = capsys.readouterr().out
    _no_raw_controls(out)
    sample_line = next(line for line in out.splitlines() if line.startswith("sample "))
    assert sample_line.endswith(ESCAPED), sample_line


def test_report_csvs_neutralise_formulas(hostile_batch, tmp_path, capsys):
    folder, _ = hostile_batch
    out = tmp_path / "report"
    assert main(["report", str(folder), "--out", str(out)]) == 0
    _no_raw_controls(capsys.readouterr().out)
    seen = 0
    for path in sorted(out.glob("*.csv")):
        with path.open(newline="", encoding="utf-8") as fh:
            for row in csv.reader(fh):
                for value in row:
                    assert not value.startswith(("=", "+", "@", "\t", "\r")), (path.name, value)
                    assert not (value.startswith("-") and not _is_number(value)), (path.name, value)
                    seen += value == "'" + HOSTILE
    assert seen, "the hostile ID (neutralised) is in no CSV"


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True
