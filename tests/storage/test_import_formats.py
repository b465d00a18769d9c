"""Other labs' exports (tests/data/imports, ground truth in expected.json) import as runs with
the right samples, peak force, press/release split, and analyze to the right key points."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from station.cli import main
from station.storage import load_run
from station.storage.importers import parse_fd_csv

IMPORTS = Path(__file__).resolve().parents[1] / "data" / "imports"
EXPECTED = json.loads((IMPORTS / "expected.json").read_text())
NAMES = sorted(EXPECTED)
@pytest.mark.parametrize("name", NAMES)
def test_sample_count_peak_and_format(name):
    truth = EXPECTED[name]
    data = parse_fd_csv(IMPORTS / name)
    assert len(data.force_n) == truth["n_samples"]
    assert data.force_n.max() == pytest.approx(truth["peak_force_n"], rel=1e-9, abs=1e-9)
    assert data.disp_mm.max() == pytest.approx(truth["travel_mm"], rel=1e-9, abs=1e-9)
    assert data.source_format == truth["format"]
    assert data.cycles == truth["cycles"]
    assert data.sign["force"] == truth.get("sign_force", "as in file")
    assert data.sign["displacement"] == truth.get("sign_disp", "as in file")


@pytest.mark.parametrize("name", NAMES)
def test_press_release_split(name):
    """Press starts at the last rest sample before the stand moves and turns to release right
    after the bottom hold (the hold stays with the press, as for live runs); no lag."""
    truth = EXPECTED[name]
    data = parse_fd_csv(IMPORTS / name)
    assert int(np.flatnonzero(data.direction == -1)[0]) == truth["first_release_index"]
    first_press = int(np.flatnonzero(data.direction == 1)[0])
    leaves_band = int(np.flatnonzero(data.disp_mm > 0.02 * truth["travel_mm"])[0])
    assert truth["press_start_index"] - 1 <= first_press <= leaves_band
    assert np.all(data.direction[first_press:truth["first_release_index"]] == 1)


@pytest.mark.parametrize("name", NAMES)
def test_imported_run_analyzes_to_the_truth(name, tmp_path, capsys):
    truth = EXPECTED[name]
    assert main(["import", str(IMPORTS / name), "--runs-dir", str(tmp_path)]) == 0
    path = capsys.readouterr().out.strip().splitlines()[-1]
    run = load_run(path)
    meta = run.meta["extra"]["import"] if isinstance(run.meta["extra"], dict) else json.loads(run.meta["extra"])["import"]
    assert run.meta["source"] == f"import:{truth['format']}:{name}"
    assert meta["file"] == name and len(meta["sha256"]) == 64
    assert main(["analyze", path, "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["n_samples"] == truth["n_samples"]
    assert got["peak_force_n"] == pytest.approx(truth["peak_force_n"], abs=1e-9)
    assert got["peak_disp_mm"] == pytest.approx(truth["peak_disp_mm"], abs=1e-9)
    assert got["press"][0] < got["release"][0]
    if "actuation" in truth:
        for key in ("actuation", "release_point"):
            assert got[key]["disp_mm"] == pytest.approx(truth[key]["disp_mm"], abs=1e-9)
            assert got[key]["force_n"] == pytest.approx(truth[key]["force_n"], abs=1e-9)
    else:
        assert got["actuation"] is None


def test_several_runs_side_by_side_read_the_first_and_say_so():
    data = parse_fd_csv(IMPORTS / "vernier_two_runs.csv")
    assert data.columns["force"]["column"] == "Run 1: Force (N)"
    assert data.columns["displacement"]["column"] == "Run 1: Position (m)"
    assert any("several force columns" in note for note in data.notes)


def test_coarse_clock_times_are_spread_evenly():
    data = parse_fd_csv(IMPORTS / "imada_raw_gf_mm.csv")
    steps = np.diff(data.time_s)
    assert np.all(steps > 0) and np.ptp(steps) < 1e-9
    assert any("coarser than the sampling" in note for note in data.notes)


def test_rate_from_the_summary_when_there_is_no_time_column():
    data = parse_fd_csv(IMPORTS / "imada_highres_gf.csv")
    assert data.time_s[1] - data.time_s[0] == pytest.approx(0.002)


def test_encodings_are_detected():
    assert parse_fd_csv(IMPORTS / "imada_sjis.csv").encoding == "shift_jis"
    assert parse_fd_csv(IMPORTS / "texture_analyser.txt").encoding == "cp1252"
    assert parse_fd_csv(IMPORTS / "bluehill_compression.csv").encoding == "utf-8-sig"
    sauter = parse_fd_csv(IMPORTS / "sauter_semicolon_comma.csv")
    assert sauter.encoding == "cp1252" and sauter.decimal_comma and sauter.delimiter == ";"


def test_force_time_file_is_a_one_line_error_unless_mapped(tmp_path, capsys):
    src = IMPORTS / "vernier_force_time.csv"
    assert main(["import", str(src), "--runs-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "force-time" in err and "--disp-col" in err
    assert not list(tmp_path.rglob("*.h5"))
    # Mapped by hand (here: time as the x axis, for the sake of the test) it imports.
    assert main(["import", str(src), "--disp-col", "Latest: Time (s)", "--disp-unit", "mm",
                 "--runs-dir", str(tmp_path)]) == 0


def test_cli_unit_and_contact_options(tmp_path, capsys):
    src = IMPORTS / "keyswitch_contact.csv"
    assert main(["import", str(src), "--no-contact", "--disp-unit", "MM", "--force-unit", "GF",
                 "--runs-dir", str(tmp_path)]) == 0
    run = load_run(capsys.readouterr().out.strip().splitlines()[-1])
    assert not run.meta["has_contact"]
    assert run.data["force_n"].max() == pytest.approx(EXPECTED[src.name]["peak_force_n"], abs=1e-9)
    assert main(["import", str(src), "--disp-unit", "furlong", "--runs-dir", str(tmp_path)]) == 2
    assert "unknown unit 'furlong'" in capsys.readouterr().err
