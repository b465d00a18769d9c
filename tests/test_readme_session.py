"""The README's shell sessions, copied from the README and run as a user would run them.

Each ``sh`` block after "A session on the virtual rig from the shell" and "The spring run plan"
runs in bash in a fresh folder that holds the repository's ``examples/`` (the sessions use its
files by their relative paths), with this interpreter's ``station`` first on PATH and a station
config of its own. The virtual rig is the real one (real firmware, real pty).
"""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"


def block_after(marker: str) -> str:
    text = README.read_text(encoding="utf-8")
    at = text.index(marker)
    m = re.compile(r"```sh\n(.*?)```", re.S).search(text, at)
    assert m is not None, f"no sh block after {marker!r} in README.md"
    return m.group(1)


def run_session(script: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["STATION_CONFIG"] = str(cwd / "station.toml")
    # The script stops its virtual rig itself (`kill $!`); its own process group makes sure
    # that nothing it started outlives it when it fails or times out.
    proc = subprocess.Popen(["bash", "-e", "-c", script], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=240)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f"the README session did not finish within 240 s:\n{err[-2000:]}")
    finally:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.fixture
def session_dir(tmp_path):
    (tmp_path / "examples").symlink_to(REPO / "examples", target_is_directory=True)
    return tmp_path


def test_every_example_file_the_readme_names_exists():
    text = README.read_text(encoding="utf-8")
    names = set(re.findall(r"examples/[\w./-]+\.(?:json|svg|toml|sh)", text))
    assert len(names) >= 6
    for name in names:
        assert (REPO / name).is_file(), name


def test_the_mechanism_session_runs_verbatim(session_dir):
    result = run_session(block_after("A session on the virtual rig from the shell"), session_dir)
    assert result.returncode == 0, result.stderr[-2000:]
    runs = sorted((session_dir / "runs" / "demo").glob("A_cut2_*.h5"))
    assert len(runs) == 1
    assert f"runs/demo/{runs[0].name}" in result.stdout  # acquire prints the run file
    assert "RMSE" in result.stdout and "hysteresis measured" in result.stdout  # compare
    report = session_dir / "report"
    assert (report / "report.html").exists() and (report / "report.pdf").exists()
    page = (report / "report.html").read_text(encoding="utf-8")
    assert "Simulated data" in page and "seed 1" in page
    with (report / "summary.csv").open(encoding="utf-8") as fh:
        (row,) = list(csv.DictReader(fh))
    assert row["profile"] == "A" and row["verdict"] in ("pass", "fail")
    assert not (session_dir / "rig").exists()  # the rig was stopped and took its link away


def test_the_spring_run_plan_runs_verbatim_and_matches_the_script(session_dir):
    block = block_after("The spring run plan")
    script = (REPO / "examples" / "spring-run.sh").read_text(encoding="utf-8")
    body = "\n".join(ln for ln in script.splitlines()
                     if ln.strip() and not ln.lstrip().startswith("#") and ln.strip() != "set -e")
    assert body.strip() == block.strip()
    result = run_session(block, session_dir)
    assert result.returncode == 0, result.stderr[-2000:]
    assert len(list((session_dir / "runs" / "springs").glob("*.h5"))) == 3
    assert "side springs, 3 sample(s)" in result.stdout
    table = json.loads((session_dir / "lab-springs.json").read_text())
    assert table["schema"] == "station-spring-table"
