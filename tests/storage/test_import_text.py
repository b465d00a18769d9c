"""The text-level rules of the importer: encodings, separators, numbers, clock times, and the
table shapes that have no sample file of their own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from station.errors import ImportFormatError
from station.storage.import_strokes import split_strokes
from station.storage.import_text import decode, parse_number, parse_time_s, sniff_delimiter
from station.storage.importers import ImportOptions, parse_fd_csv


@pytest.mark.parametrize("raw,encoding", [
    ("Kraft [N],Weg [mm]\n".encode("utf-8-sig"), "utf-8-sig"),
    ("Force (N)\tµm\n".encode("utf-16"), "utf-16"),
    ("荷重,変位\n".encode("cp932"), "shift_jis"),
    ("Prüfung µm °C\n".encode("cp1252"), "cp1252"),
    (b"plain,ascii\n", "utf-8"),
])
def test_decode_picks_the_encoding(raw, encoding):
    assert decode(raw, "f.csv")[1] == encoding


@pytest.mark.parametrize("raw,message", [
    (b"\x89HDF\r\n\x1a\n\0\0\0\0\x01\x02", "HDF5 file"),
    (b"PK\x03\x04\x14\0\0\0", "save the sheet as CSV"),
    (b"\x00\x01\x02\x03\xff\xfe\x00\x00" * 64, "binary file"),
])
def test_binary_files_are_refused(raw, message):
    with pytest.raises(ImportFormatError, match=message):
        decode(raw, "x")


@pytest.mark.parametrize("lines,delim", [
    (["a;b", "0,5;1,5", "1,0;2,0"], ";"),
    (["a\tb", "0,5\t1,5", "1\t2"], "\t"),
    (["a,b", "1,2", "3,4"], ","),
    (["time  force  disp", "0.0  1.0  2.0", "0.1  1.1  2.1"], " "),
])
def test_sniff_delimiter(lines, delim):
    assert sniff_delimiter(lines) == delim


@pytest.mark.parametrize("cell,comma,value,unit", [
    ("-1.25", False, -1.25, None), ("1,25", True, 1.25, None), ("1.234,5", True, 1234.5, None),
    ('"1,234.5"', False, 1234.5, None), ("+3.00N", False, 3.0, "N"), ("12 gf", False, 12.0, "gf"),
    ("1e-3", False, 1e-3, None), ("1 234,5", True, 1234.5, None),
])
def test_parse_number(cell, comma, value, unit):
    assert parse_number(cell, comma) == (pytest.approx(value), unit)


@pytest.mark.parametrize("cell", ["", "OK", "--", "10:30", "12/26/2024", "1.2.3"])
def test_not_numbers(cell):
    with pytest.raises(ValueError):
        parse_number(cell)


@pytest.mark.parametrize("cell,seconds", [
    ("10:30:52 AM", 37852), ("12:00:01 AM", 1), ("01:02:03 PM", 46923), ("00:01:02.25", 62.25),
    ("01:02.5", 62.5), ("2026/12/01 10:15:22.5", 36922.5), ("3,5", 3.5),
])
def test_parse_time(cell, seconds):
    assert parse_time_s(cell, decimal_comma=True) == pytest.approx(seconds)
    assert math.isnan(parse_time_s("soon"))


def test_headerless_file_mapped_by_column_numbers(tmp_path):
    src = tmp_path / "bare.txt"
    rows = [f"{i * 0.01:.2f} {d:.2f} {2 * d:.3f}" for i, d in enumerate([0, 0, 1, 2, 3, 2, 1, 0, 0])]
    src.write_text("\n".join(rows) + "\n")
    with pytest.raises(ImportFormatError, match="column numbers"):
        parse_fd_csv(src)
    data = parse_fd_csv(src, ImportOptions(force_col="3", force_unit="N", disp_col="2", disp_unit="mm"))
    assert data.force_n.max() == pytest.approx(6.0) and data.disp_mm.max() == pytest.approx(3.0)
    assert data.delimiter == " " and data.cycles == 1


def test_unreadable_rows_are_counted_or_refused(tmp_path):
    src = tmp_path / "gaps.csv"
    body = [f"{d},{d * 0.5}" for d in (0, 1, 2, 3, 2, 1, 0)]
    src.write_text("Stroke (mm),Force (N)\n" + "\n".join(body[:3] + ["--,--"] + body[3:]) + "\n")
    assert parse_fd_csv(src).skipped_rows == 1
    bad = tmp_path / "bad.csv"
    rows = [f"{d},{d * 0.5}" for d in range(3)] + ["x,y"] * 10
    bad.write_text("Stroke (mm),Force (N)\n" + "\n".join(rows) + "\n")
    with pytest.raises(ImportFormatError, match=r"line 5: 10 of 13 data rows"):
        parse_fd_csv(bad)


def test_mostly_positive_data_keeps_its_sign_and_keep_sign_is_honoured(tmp_path):
    src = tmp_path / "neg.csv"
    src.write_text("Extension (mm),Load (N)\n" + "\n".join(f"{-d},{-d}" for d in (0, 1, 2, 1, 0)) + "\n")
    flipped = parse_fd_csv(src)
    assert flipped.sign == {"force": "flipped", "displacement": "flipped"} and flipped.force_n.max() == 2
    kept = parse_fd_csv(src, ImportOptions(auto_sign=False))
    assert kept.sign["force"] == "as in file" and kept.force_n.min() == -2


def test_split_slow_quantised_stroke_has_no_rests_inside():
    """A slow stand: 0.005 mm counts, often the same count several samples running."""
    rng = np.random.default_rng(0)
    up = np.cumsum(rng.choice([0, 0.005, 0.005, 0.01], 1200))
    up = up[up <= 3.975]
    d = np.round(np.concatenate([np.zeros(17), up, np.full(25, 3.975), up[::-1], [-0.01], np.full(6, -0.025)]) / 0.005) * 0.005
    split = split_strokes(d)
    changes = [(int(i), int(split.direction[i])) for i in np.flatnonzero(np.diff(split.direction)) + 1]
    assert split.cycles == 1 and [c[1] for c in changes] == [1, -1, 0]
    top = np.flatnonzero(d == d.max())
    assert changes[1][0] == top[-1] + 1  # the hold at the bottom stays with the press


def test_contact_as_a_voltage_level_and_as_words(tmp_path):
    d = [0, 1, 2, 3, 4, 3, 2, 1, 0]
    volts = ["0.02", "0.01", "4.98", "5.01", "4.99", "5.00", "4.97", "0.03", "0.00"]
    src = tmp_path / "volts.csv"
    src.write_text("Travel (mm),Force (N),Switch (V)\n" + "\n".join(
        f"{x},{x * 0.4},{v}" for x, v in zip(d, volts)) + "\n")
    data = parse_fd_csv(src)
    assert data.contact.tolist() == [0, 0, 1, 1, 1, 1, 1, 0, 0]
    assert any("closed above" in n for n in data.notes)
    words = tmp_path / "words.csv"
    words.write_text("Travel (mm);Force (N);Contact\n" + "\n".join(
        f"{x};{x * 0.4};{'true' if c else 'false'}" for x, c in zip(d, data.contact)) + "\n")
    assert parse_fd_csv(words).contact.tolist() == data.contact.tolist()


@pytest.mark.parametrize("cell,key,unit", [
    ("Kraft/N", "kraft", "N"), ('Force, N', "force", "N"), ("Position in mm", "position", "mm"),
    ("Load [lbF]", "load", "lbF"), ("Latest: Force (N)", "force", "N"), ("force_gf", "force", "gf"),
    ("Load/Unload", "load/unload", None),
])
def test_column_names_and_units(cell, key, unit):
    from station.storage.importers import split_name

    col = split_name(cell)
    assert (col.key, col.unit) == (key, unit)


def test_unreadable_placeholder_column_loses_to_the_real_one(tmp_path):
    src = tmp_path / "imada.csv"
    rows = [f"{i + 1},{d * 10:.1f},gf,{d:.3f},mm,OK,--,10:00:0{i} AM" for i, d in enumerate([0, 1, 2, 1, 0])]
    src.write_text("No.,Force,Unit,Displacement,Unit,Judge,Position,Time (hh:mm:ss)\n" + "\n".join(rows) + "\n")
    data = parse_fd_csv(src)
    assert data.columns["displacement"]["column"] == "Displacement"
    assert data.time_s[-1] == pytest.approx(4.0)
    assert any("time unit" in n for n in data.notes)


def test_active_low_contact_is_inverted(tmp_path):
    d = [0, 0, 1, 2, 3, 4, 3, 2, 1, 0, 0]
    low = [1, 1, 1, 0, 0, 0, 0, 0, 1, 1, 1]
    src = tmp_path / "pullup.csv"
    src.write_text("Travel (mm),Force (N),Contact\n" + "\n".join(
        f"{x},{x * 0.4},{c}" for x, c in zip(d, low)) + "\n")
    data = parse_fd_csv(src)
    assert data.contact.tolist() == [1 - c for c in low]
    assert any("active low" in n for n in data.notes)


def test_a_displacement_that_never_moves_is_an_error(tmp_path):
    src = tmp_path / "nostand.csv"
    src.write_text("No.,Force,Unit,Displacement,Unit\n" + "\n".join(
        f"{i},{f},N,0.000,mm" for i, f in enumerate([0, 1, 2, 1, 0])) + "\n")
    with pytest.raises(ImportFormatError, match="never changes"):
        parse_fd_csv(src)


def test_full_width_japanese_headers(tmp_path):
    src = tmp_path / "jp.csv"
    rows = [f"{i},{d * 0.3:.2f},{d:.2f}" for i, d in enumerate([0, 1, 2, 3, 2, 1, 0])]
    src.write_bytes(("番号,荷重（Ｎ）,変位（ｍｍ）\n" + "\n".join(rows) + "\n").encode("cp932"))
    data = parse_fd_csv(src)
    assert data.encoding == "shift_jis" and data.force_n.max() == pytest.approx(0.9)
    assert data.columns["force"]["unit"] == "N" and data.columns["displacement"]["unit"] == "mm"


def test_side_by_side_tests_of_different_length(tmp_path):
    """Mecmesin Emperor style: tests side by side, four columns each, the second longer."""
    short = [0, 1, 2, 1, 0]
    long = [0, 1, 2, 3, 4, 5, 6, 5, 4, 3, 2, 1, 0] * 3
    lines = ["Emperor export", "", "Test 1,,,,Test 2,,,",
             "Load (N),Distance (mm),Time (min),Event,Load (N),Distance (mm),Time (min),Event"]
    for i, d in enumerate(long):
        first = f"{short[i] * 0.5},{short[i]},{i / 600:.4f},0" if i < len(short) else ",,,"
        lines.append(f"{first},{d * 0.5},{d},{i / 600:.4f},0")
    src = tmp_path / "emperor.csv"
    src.write_text("\n".join(lines) + "\n")
    data = parse_fd_csv(src)
    assert len(data.force_n) == len(short) and data.skipped_rows == 0
    assert any("longer run" in n for n in data.notes) and any("several force" in n for n in data.notes)
    second = parse_fd_csv(src, ImportOptions(force_col="5", disp_col="6", time_col="7"))
    assert len(second.force_n) == len(long) and second.cycles == 3


def test_space_aligned_columns_with_names_of_several_words(tmp_path):
    src = tmp_path / "aligned.txt"
    rows = [f"{i * 0.1:8.2f}   {d * 0.2:8.3f}   {d:8.3f}" for i, d in enumerate([0, 1, 2, 3, 2, 1, 0])]
    src.write_text("Time (s)   Force (N)   Travel (mm)\n" + "\n".join(rows) + "\n")
    data = parse_fd_csv(src)
    assert data.delimiter == " " and data.force_n.max() == pytest.approx(0.6)
    assert data.columns["displacement"]["column"] == "Travel (mm)"


def test_vernier_format_text_export(tmp_path):
    """Logger Pro / Graphical Analysis text layout: a data-set header, long names, short
    names and units rows, a blank line, then tab-separated numbers (push negative)."""
    d = [0, 0.001, 0.002, 0.003, 0.002, 0.001, 0]
    rows = [f"{i * 0.05:.2f}\t{-x * 500:.3f}\t{x:.4f}" for i, x in enumerate(d)]
    head = ["Vernier Format 2", "spring.cmbl 12/1/2026 10:15:22 .", "Latest",
            "Time\tForce\tPosition", "t\tF\tx", "s\tN\tm", ""]
    src = tmp_path / "spring.txt"
    src.write_text("\n".join(head + rows) + "\n")
    data = parse_fd_csv(src)
    assert data.disp_mm.max() == pytest.approx(3.0) and data.force_n.max() == pytest.approx(1.5)
    assert data.sign["force"] == "flipped" and data.columns["time"]["unit"] == "s"
