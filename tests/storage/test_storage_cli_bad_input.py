"""show / export / recover / runs given something that is not a run: one line on stderr,
exit code 2, and the file left exactly as it was."""

from __future__ import annotations

from pathlib import Path

import h5py
import pytest

from station.cli import main

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "runs" / "station-run-v1.h5"


@pytest.fixture
def not_runs(tmp_path):
    text = tmp_path / "notes.h5"
    text.write_text("not hdf5 at all\n")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as h5:
        h5["x"] = [1, 2, 3]
    folder = tmp_path / "folder.h5"
    folder.mkdir()
    return {"text": text, "other": other, "folder": folder}


@pytest.mark.parametrize("command", [["show"], ["export", "--csv"], ["recover"], ["runs"]])
@pytest.mark.parametrize("kind", ["text", "other"])
def test_a_file_that_is_not_a_run_is_refused(command, kind, not_runs, capsys):
    path = not_runs[kind]
    before = path.read_bytes()
    code = main([command[0], str(path), *command[1:]])
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.err.startswith("error:") and captured.err.count("\n") == 1
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == ["folder.h5", "notes.h5", "other.h5"]


def test_recover_of_one_closed_run_says_so(tmp_path, capsys):
    run = tmp_path / FIXTURE.name
    run.write_bytes(FIXTURE.read_bytes())
    assert main(["recover", str(run)]) == 0
    assert "closed properly" in capsys.readouterr().out
    assert run.read_bytes() == FIXTURE.read_bytes()


@pytest.mark.parametrize("option", [["--height", "0"], ["--width", "3"]])
def test_show_checks_its_plot_size_before_printing_anything(option, capsys):
    assert main(["show", str(FIXTURE), *option]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1


@pytest.mark.parametrize("command", [["show"], ["export", "--csv"]])
def test_a_run_with_a_damaged_metadata_attribute_is_one_line(command, tmp_path, capsys):
    run = tmp_path / "damaged.h5"
    run.write_bytes(FIXTURE.read_bytes())
    with h5py.File(run, "a") as h5:
        h5["entry"].attrs["calibration"] = "{not json"
    code = main([command[0], str(run), *command[1:]])
    err = capsys.readouterr().err
    assert code == 2 and "calibration" in err and "damaged" in err and err.count("\n") == 1
