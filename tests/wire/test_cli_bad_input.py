"""Bad input to the wire-side commands: one line on stderr, exit code 2, nothing started.

In-process (``station.cli.main``) so that the many cases stay fast; the real-process form is
checked elsewhere (tests/wire/test_probe_cli.py, tests/acquire/test_acquire_cli.py).
"""

from __future__ import annotations

import pytest

from station.cli import main


@pytest.fixture
def places(tmp_path):
    (tmp_path / "plain.txt").write_text("not a port\n")
    (tmp_path / "folder").mkdir()
    return tmp_path


CASES = [
    (["probe", "{tmp}/plain.txt"], "is a regular file, not a serial port"),
    (["probe", "{tmp}/folder"], "is a folder, not a serial port"),
    (["probe", "/dev/null"], "is not a serial port"),
    (["probe", "{tmp}/nothing-here"], "no such serial port"),
    (["probe", "/dev/null", "--rate", "7"], "--rate must be one of"),
    (["probe", "/dev/null", "--timeout", "0"], "--timeout"),
    (["probe", "/dev/null", "--samples", "-3"], "--samples"),
    (["probe", "/dev/null", "--samples", "5", "--dump", "{tmp}/folder"], "is a folder"),
    (["sim", "--time-scale", "nan"], "--time-scale"),
    (["sim", "--time-scale", "inf"], "--time-scale"),
    (["sim", "--ledger", "{tmp}/folder"], "is a folder"),
    (["sim", "--truth", "{tmp}/folder"], "is a folder"),
    (["sim", "--faults", "drop=2"], "between 0 and 1"),
    (["sim", "--faults", "reset_at=soon"], "not a time"),
    (["acquire", "--sample", "x", "--progress-every", "-1"], "--progress-every"),
    (["acquire", "--sample", "x", "--tare", "--tare-window", "0"], "--tare-window"),
    (["acquire", "--sample", "x", "--min-free-mb", "-1"], "--min-free-mb"),
    (["acquire", "--sample", "x", "--duration", "inf"], "--duration"),
    (["acquire", "--sample", "x", "--port", "{tmp}/plain.txt"], "regular file"),
    (["firmware", "install", "--dry-run", "{tmp}/plain.txt"], "is not a folder"),
    (["firmware", "install", "--dry-run", "{tmp}/folder"], "no boot_out.txt"),
]


@pytest.mark.parametrize("argv,message", CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_input_is_one_line_and_exit_2(argv, message, places, capsys, monkeypatch):
    monkeypatch.setenv("STATION_CONFIG", str(places / "station.toml"))
    before = sorted(p.name for p in places.iterdir())
    code = main([a.replace("{tmp}", str(places)) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert message in err and err.strip().count("\n") == 0, err
    assert sorted(p.name for p in places.iterdir()) == before  # nothing created
