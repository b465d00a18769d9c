"""Every command that reads a file, given a file that is not what it expects (random bytes,
deep nesting, empty, binary, not UTF-8): exit 2 and one line on stderr, never a traceback or
an internal error. The five inputs issue 10 named are checked in real processes."""

from __future__ import annotations

import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from station.cli import main

ROOT = Path(__file__).resolve().parents[1]
GOOD_RUN = ROOT / "tests" / "data" / "runs" / "station-run-v1.h5"

_rng = random.Random(10)
PAYLOADS = {
    "random": bytes(_rng.randrange(256) for _ in range(4096)),
    "random-small": bytes(_rng.randrange(256) for _ in range(37)),
    "empty": b"",
    "binary": b"\x89PNG\r\n\x1a\n" + b"\x00" * 2048,
    "not-utf8": b'{"name": "caf\xe9", "points": [[0, 0]]}',
    "deep-json": b"[" * 200_000 + b"]" * 200_000,
    "deep-object": b'{"a":' * 100_000 + b"1" + b"}" * 100_000,
    "deep-toml": b"a = " + b"[" * 100_000 + b"]" * 100_000,
    "hdf5-signature": b"\x89HDF\r\n\x1a\n" + bytes(_rng.randrange(256) for _ in range(2000)),
}

#: command line with {f} for the bad file, and the bad file's suffix
COMMANDS = {
    "estimate-profile": (["estimate", "{f}"], ".json"),
    "estimate-svg": (["estimate", "{f}"], ".svg"),
    "estimate-right": (["estimate", "--right", "{f}"], ".json"),
    "estimate-spring-table": (["estimate", "--spring-table", "{f}"], ".json"),
    "springs-table": (["springs", "--spring-table", "{f}"], ".json"),
    "compare-profile": (["compare", "{run}", "--profile", "{f}"], ".json"),
    "report-limits": (["report", "{batch}", "--out", "{out}", "--limits", "{f}"], ".json"),
    "import": (["import", "{f}", "--runs-dir", "{out}"], ".csv"),
    "plan": (["app", "--plan", "{f}"], ".toml"),
    "calibration": (["calibrate"], ".toml"),  # the station config, via STATION_CONFIG
    "fit-fea": (["fit", "{run}", "--fea", "{f}"], ".csv"),
    "show": (["show", "{f}"], ".h5"),
    "analyze": (["analyze", "{f}"], ".h5"),
    "fit": (["fit", "{f}"], ".h5"),
    "compare": (["compare", "{f}"], ".h5"),
    "export": (["export", "--csv", "{f}", "--out", "{out}/x.csv"], ".h5"),
    "recover": (["recover", "{f}"], ".h5"),
    "runs": (["runs", "{f}"], ".h5"),
}


@pytest.fixture(scope="module")
def good_batch(tmp_path_factory):
    folder = tmp_path_factory.mktemp("batch")
    shutil.copy(GOOD_RUN, folder / GOOD_RUN.name)
    return folder


@pytest.mark.timeout(120)
@pytest.mark.parametrize("payload", sorted(PAYLOADS))
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_a_bad_file_is_a_one_line_error(command, payload, good_batch, tmp_path, capsys, monkeypatch):
    argv, suffix = COMMANDS[command]
    bad = tmp_path / f"bad{suffix}"
    bad.write_bytes(PAYLOADS[payload])
    out = tmp_path / "out"
    out.mkdir()
    monkeypatch.setenv("STATION_CONFIG", str(bad if command == "calibration" else tmp_path / "none.toml"))
    monkeypatch.delenv("STATION_DEBUG", raising=False)
    args = [a.format(f=bad, run=good_batch / GOOD_RUN.name, batch=good_batch, out=out) for a in argv]
    rc = main(args)
    err = capsys.readouterr().err
    assert rc == 2, (rc, err)
    assert err.count("\n") == 1 and err.startswith("error: "), err
    assert "Traceback" not in err and "internal error" not in err, err
    assert list(out.iterdir()) == [], "a refused input left files behind"


def _station(*args, cwd):
    return subprocess.run([sys.executable, "-m", "station", *args], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


def test_the_inputs_named_in_issue_10_in_real_processes(tmp_path):
    (tmp_path / "latin1.json").write_bytes(PAYLOADS["not-utf8"])
    (tmp_path / "deep.json").write_bytes(PAYLOADS["deep-json"])
    cases = [
        (["estimate", "latin1.json"], "not UTF-8"),
        (["estimate", "deep.json"], "nested too deeply"),
        (["sim", "--link", "/proc/x"], "cannot create the link /proc/x"),
        (["import", str(GOOD_RUN), "--cut", "99999999999999999999"], "--cut: 99999999999999999999 is out of range"),
        (["acquire", "--sample", "s", "--cut", "-99999999999999999999"], "is out of range"),
    ]
    for argv, message in cases:
        res = _station(*argv, cwd=tmp_path)
        assert res.returncode == 2, (argv, res.returncode, res.stderr)
        assert res.stderr.count("\n") == 1 and message in res.stderr, (argv, res.stderr)
