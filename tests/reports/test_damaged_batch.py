"""A batch folder with damaged run files next to good ones: each reading command names the
damaged file in one line and carries on with the others; the report covers the good runs and
lists the skipped files in its provenance; the app's Runs screen lists them as unreadable."""

import shutil

import pytest
from report_runs import mechanism_batch, spring_batch

from station.cli import main


@pytest.fixture
def damaged_batch(tmp_path):
    return _damaged(tmp_path, mechanism_batch(tmp_path / "runs", batch="b1", samples=("A",),
                                              scales=(1.0, 0.99, 1.01)))


def _damaged(tmp_path, good):
    runs = tmp_path / "runs"
    raw = bytearray(good[1].read_bytes())
    flipped = good[1].with_name("flipped.h5")
    for i in range(200):  # 200 bytes flipped a third of the way in (metadata and data)
        raw[len(raw) // 3 + i] ^= 0xFF
    flipped.write_bytes(raw)
    truncated = good[1].with_name("truncated.h5")
    truncated.write_bytes(good[1].read_bytes()[: len(raw) // 2])
    return runs / "b1", good, [flipped, truncated]


def _err_lines(err):
    lines = err.splitlines()
    assert all(line.startswith("error: ") for line in lines), err
    assert "internal error" not in err and "Traceback" not in err, err
    return lines


@pytest.mark.parametrize("command", ["analyze", "compare", "fit"])
def test_commands_over_several_runs_name_the_damaged_and_carry_on(tmp_path, capsys, command):
    good = (spring_batch(tmp_path / "runs", batch="b1") if command == "fit" else
            mechanism_batch(tmp_path / "runs", batch="b1", samples=("A",), scales=(1.0, 0.99, 1.01)))
    folder, good, damaged = _damaged(tmp_path, good)
    assert main([command, *map(str, sorted(folder.glob("*.h5"))), "--json"]) == 2
    cap = capsys.readouterr()
    lines = _err_lines(cap.err)
    assert len(lines) == len(damaged), cap.err
    for path in damaged:
        assert sum(path.name in line for line in lines) == 1, cap.err
    for path in good:
        assert path.name in cap.out, f"{command} left out the good run {path.name}"


@pytest.mark.parametrize("command", [["show"], ["export", "--csv"], ["analyze"]])
def test_one_damaged_run_is_one_line(damaged_batch, capsys, command, tmp_path):
    _, _, damaged = damaged_batch
    for path in damaged:
        extra = ["--out", str(tmp_path / f"{path.stem}.csv")] if command[0] == "export" else []
        assert main([*command, str(path), *extra]) == 2
        lines = _err_lines(capsys.readouterr().err)
        assert len(lines) == 1 and path.name in lines[0], lines
    assert not list(tmp_path.glob("*.csv")), "an export of a damaged run left a CSV"


def test_the_report_covers_the_good_runs_and_lists_the_skipped(damaged_batch, tmp_path, capsys):
    folder, good, damaged = damaged_batch
    out = tmp_path / "report"
    assert main(["report", str(folder), "--out", str(out)]) == 0
    page = (out / "report.html").read_text(encoding="utf-8")
    provenance = page[page.index('id="provenance"'):]
    provenance = provenance[: provenance.index("</section>")]
    assert "Files skipped" in provenance
    for path in damaged:
        assert path.name in provenance, f"{path.name} not in the provenance"
    summary = (out / "summary.csv").read_text(encoding="utf-8").splitlines()
    assert summary[1].split(",")[:2] == ["A", str(len(good))], summary


def test_runs_lists_the_damaged_as_unreadable(damaged_batch, capsys):
    folder, good, damaged = damaged_batch
    shutil.copy(damaged[0], folder / "copy.h5")
    assert main(["runs", str(folder)]) == 0
    rows = capsys.readouterr().out.splitlines()[2:]
    unreadable = [r for r in rows if " unreadable " in r]
    assert len(unreadable) == len(damaged) + 1 and len(rows) == len(good) + len(damaged) + 1, rows
