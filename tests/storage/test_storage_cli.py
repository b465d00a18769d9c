"""The storage commands as a user runs them: import, runs, show, export, recover."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from station.cli import main
from station.storage import load_run

IMPORTS = Path(__file__).resolve().parents[1] / "data" / "imports"
FIXTURE = Path(__file__).resolve().parents[1] / "data" / "runs" / "station-run-v1.h5"


def last_line(text: str) -> str:
    return text.strip().splitlines()[-1]


def test_import_prints_the_path_last_and_runs_lists_it(tmp_path, capsys):
    runs = tmp_path / "runs"
    assert main(["import", str(IMPORTS / "imada_force_recorder.csv"), "--sample", "gauge 1",
                 "--batch", "lab-B", "--runs-dir", str(runs)]) == 0
    path = Path(last_line(capsys.readouterr().out))
    assert path.exists() and path.parent == runs / "lab-B"
    run = load_run(path)
    assert len(run.data) == 800 and run.meta["source"] == "import:imada-force-recorder:imada_force_recorder.csv"
    assert main(["runs", str(runs)]) == 0
    table = capsys.readouterr().out
    assert "gauge 1" in table and "800" in table and "lab-B" in table


def test_import_never_overwrites_and_rejects_bad_files(tmp_path, capsys):
    runs = tmp_path / "runs"
    for _ in range(2):
        assert main(["import", str(IMPORTS / "imada_force_recorder.csv"), "--runs-dir", str(runs)]) == 0
    assert len(list(runs.rglob("*.h5"))) == 2
    bad = tmp_path / "bad.csv"
    bad.write_text("just,some\nwords,here\n")
    capsys.readouterr()
    assert main(["import", str(bad), "--runs-dir", str(runs)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "force" in err
    assert main(["import", str(tmp_path / "missing.csv")]) == 2
    assert len(list(runs.rglob("*.h5"))) == 2


def test_show_prints_metadata_and_a_plot(capsys):
    assert main(["show", str(FIXTURE), "--width", "60", "--height", "12"]) == 0
    out = capsys.readouterr().out
    assert "fixture-bump" in out and "status           ok" in out
    assert "displacement (mm)" in out and "press" in out


def test_export_csv_with_units_row(tmp_path, capsys):
    out_file = tmp_path / "fixture.csv"
    assert main(["export", str(FIXTURE), "--csv", "--out", str(out_file)]) == 0
    rows = list(csv.reader(out_file.open()))
    assert rows[1][rows[0].index("force")] == "N" and len(rows) == 2 + 600
    assert main(["export", str(FIXTURE), "--csv", "--out", str(out_file)]) == 2  # never overwrites


def test_recover_on_a_clean_folder_and_bad_paths(tmp_path, capsys):
    assert main(["recover", str(tmp_path)]) == 0
    assert "nothing to recover" in capsys.readouterr().out
    assert main(["recover", str(tmp_path / "nope")]) == 2
    assert main(["show", str(tmp_path / "nope.h5")]) == 2
    (tmp_path / "fake.h5").write_text("not a run")
    assert main(["show", str(tmp_path / "fake.h5")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err


@pytest.mark.parametrize("unit", ["N", "mN", "gf", "kgf", "lbf"])
def test_import_force_unit_option(tmp_path, capsys, unit):
    src = tmp_path / "x.csv"
    src.write_text("pos,load\n0,0\n1,1\n2,2\n1,1\n0,0\n")
    assert main(["import", str(src), "--force-col", "load", "--force-unit", unit, "--disp-col", "pos",
                 "--disp-unit", "mm", "--runs-dir", str(tmp_path / "r")]) == 0
    run = load_run(last_line(capsys.readouterr().out))
    assert run.data["force_n"].max() > 0


def test_import_a_spring_test(tmp_path, capsys):
    src = tmp_path / "spring.csv"
    src.write_text("Extension (mm),Load (N)\n0,0\n0.5,0.6\n1.0,1.2\n0.5,0.6\n0,0\n")
    assert main(["import", str(src), "--spring", "side:1.0", "--runs-dir", str(tmp_path / "r")]) == 0
    run = load_run(last_line(capsys.readouterr().out))
    assert run.meta["rig"] == "side-spring" and run.spring == {"kind": "side", "thickness_mm": 1.0}
    assert run.data["force_n"].max() == pytest.approx(1.2)
