"""CSV export with a units row, and import of other rigs' CSV / force-gauge exports."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from storage_rows import rows

from station.errors import ImportFormatError, StorageError
from station.storage import RunWriter, load_run
from station.storage.export import export_csv
from station.storage.importers import ImportOptions, import_file, parse_fd_csv

IMPORTS = Path(__file__).resolve().parents[1] / "data" / "imports"


def test_export_has_names_and_units_rows_and_never_overwrites(tmp_path):
    with RunWriter.create(tmp_path, sample="s") as w:
        w.append(rows(0, 50))
    out = export_csv(w.path)
    table = list(csv.reader(out.open()))
    assert table[0][:4] == ["time", "seq", "force", "displacement"]
    assert table[1][:4] == ["s", "", "N", "mm"]
    assert len(table) == 2 + 50 and float(table[2 + 49][1]) == 49
    with pytest.raises(StorageError, match="exists"):
        export_csv(w.path)


def test_exported_csv_imports_back(tmp_path):
    with RunWriter.create(tmp_path, sample="s") as w:
        w.append(rows(0, 400))
    out = export_csv(w.path, tmp_path / "s.csv")
    back = load_run(import_file(out, tmp_path / "runs", sample="again"))
    original = load_run(w.path)
    assert np.allclose(back.data["force_n"], original.data["force_n"], rtol=1e-5, atol=1e-6)
    assert np.allclose(back.data["disp_mm"], original.data["disp_mm"], rtol=1e-5, atol=1e-6)


def test_imada_force_recorder_export():
    data = parse_fd_csv(IMPORTS / "imada_force_recorder.csv")
    assert data.source_format == "imada-force-recorder" and len(data.force_n) == 800
    assert data.force_n.max() == pytest.approx(2.41, abs=0.02)  # compression made positive
    assert data.cycles == 2
    assert "Model,ZTA-50N" in data.header_lines
    press = data.direction == 1
    peak_index = int(np.argmax(data.disp_mm))
    assert press[peak_index - 5] and (data.direction[peak_index + 10] == -1)


def test_generic_csv_with_units_row_decimal_comma_and_contact(tmp_path):
    opts = ImportOptions(force_col="force", disp_col="disp", contact_col="switch")
    data = parse_fd_csv(IMPORTS / "generic_semicolon_mN_um.csv", opts)
    assert data.disp_mm.max() == pytest.approx(4.0)  # um -> mm
    assert data.force_n.max() == pytest.approx(1.3)  # mN -> N
    assert data.contact.sum() > 0 and data.cycles == 1
    path = import_file(IMPORTS / "generic_semicolon_mN_um.csv", tmp_path, sample="x", opts=opts)
    run = load_run(path)
    assert run.meta["source"].startswith("import:") and run.meta["has_contact"]
    assert not run.meta["raw_counts"]


@pytest.mark.parametrize("unit,factor", [("gf", 9.80665e-3), ("kgf", 9.80665), ("lbf", 4.4482216), ("N", 1)])
def test_force_units(tmp_path, unit, factor):
    src = tmp_path / "f.csv"
    src.write_text("pos,load\n0,0\n1,2\n2,4\n1,2\n0,0\n")
    data = parse_fd_csv(src, ImportOptions(force_col="load", force_unit=unit, disp_col="pos", disp_unit="in"))
    assert data.force_n.max() == pytest.approx(4 * factor, rel=1e-6)
    assert data.disp_mm.max() == pytest.approx(2 * 25.4)


@pytest.mark.parametrize("text,message", [
    ("a,b\n1,2\n", "no column names above the data"),
    ("force,displacement\n1,2\n2,3\n", "line 2: cannot tell the force unit; give --force-unit"),
    ("force (N),displacement (mm)\nx,y\n", "no rows of numbers"),
    ("force (N),displacement (mm)\n1,2\n", "fewer than 2 rows"),
    ("time (s),force (N)\n0,1\n1,2\n", "no displacement"),
    ("force (N),displacement (mm),contact\n1,2,0\n2,3,maybe\n", "line 3: contact value 'maybe'"),
    ("No.,Force,Unit,Displacement,Unit\n1,1,N,0,mm\n2,2,furlong,1,mm\n", "line 3: unknown force unit"),
    ("force (N),displacement (furlong)\n1,2\n2,3\n", "unknown displacement unit"),
])
def test_bad_import_files_are_one_line_errors(tmp_path, text, message):
    src = tmp_path / "bad.csv"
    src.write_text(text)
    with pytest.raises(ImportFormatError, match=message):
        parse_fd_csv(src)


def test_gauge_export_with_clock_times_and_glued_units(tmp_path):
    src = tmp_path / "gauge.csv"
    lines = ["Model,DS2-20N", "Peak,+3.00N", "", "No.,Force,Unit,Displacement,Unit,Judge,Time"]
    disp = [0, 1, 2, 3, 2, 1, 0]
    for i, d in enumerate(disp):
        lines.append(f"{i + 1},{d * 1.0:.2f}N,N,{d * 100},um,OK,00:00:{i * 0.5:05.2f}")
    src.write_text("\n".join(lines) + "\n")
    data = parse_fd_csv(src)
    assert len(data.force_n) == 7 and data.force_n.max() == pytest.approx(3.0)
    assert data.disp_mm.max() == pytest.approx(0.3)
    assert data.time_s[-1] == pytest.approx(3.0) and data.source_format == "imada-force-recorder"
