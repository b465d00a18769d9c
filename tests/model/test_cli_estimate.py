"""``station estimate`` and ``station springs`` run as a user runs them (real subprocesses)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from sandbox_fixtures import FIXTURES

STATION = [sys.executable, "-m", "station"]


def station(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([*STATION, *args], capture_output=True, text=True, timeout=60, cwd=cwd)


def test_json_is_one_object_per_profile_with_the_listed_keys(tmp_path):
    a = tmp_path / "bump.json"
    a.write_text(json.dumps({"points": [[0, 0], [0, 10], [1, 11.5], [0, 13], [0, 16.5]]}))
    b = tmp_path / "flat.json"
    b.write_text(json.dumps({"name": "flat one", "points": [[0, 0], [0, 4.5], [0, 14.5], [0, 16.5]]}))
    out = station("estimate", str(a), str(b), "--format", "json", "--no-base-spring")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 2
    objs = [json.loads(line) for line in lines]
    for obj in objs:
        assert {"name", "d_mm", "forward_n", "reverse_n", "base_n", "status", "sticking_mm", "warnings"} <= obj.keys()
        assert len(obj["d_mm"]) == 51
    assert [o["name"] for o in objs] == ["bump", "flat one"]
    assert objs[0]["sticking_mm"] and all(len(r) == 2 for r in objs[0]["sticking_mm"])


def test_cli_json_reproduces_the_sandbox_fixture():
    fx = next(p for p in FIXTURES if "triangle" in p.name)
    ref = json.loads(fx.read_text())
    for extra in (["--no-base-spring"], []):  # the export's spring_enabled applies by default
        out = station("estimate", str(fx), "--format", "json", *extra)
        assert out.returncode == 0, out.stderr
        obj = json.loads(out.stdout)
        assert np.abs(np.array(obj["forward_n"]) - ref["force"]).max() < 1e-6
        assert np.abs(np.array(obj["reverse_n"]) - ref["forceReverse"]).max() < 1e-6
    forced = json.loads(station("estimate", str(fx), "--format", "json", "--base-spring").stdout)
    assert max(forced["base_n"]) > 2.0


def test_csv_and_plot_formats(tmp_path):
    out = station("estimate", "--format", "csv", "--symmetric")
    assert out.returncode == 0, out.stderr
    rows = out.stdout.strip().splitlines()
    assert rows[0].startswith("name,mode,d_mm,forward_n,reverse_n,base_n,status,left_force_n")
    assert "right_force_n" in rows[0] and len(rows) == 52
    plot = station("estimate", "--format", "plot", "--width", "80", "--height", "15")
    assert plot.returncode == 0, plot.stderr
    assert "press" in plot.stdout and "release" in plot.stdout and "peak" in plot.stdout


@pytest.mark.parametrize(
    "args, needle",
    [
        (["estimate", "missing.json"], "cannot read profile"),
        (["estimate", "--step", "0.3"], "whole number of steps"),
        (["estimate", "--side-thickness", "1.55"], "matches no spring"),
        (["estimate", "--side-thickness", "3"], "outside the table"),
        (["estimate", "--mode", "fast"], "invalid choice"),
        (["estimate", "--friction", "-1"], "--friction"),
        (["estimate", "--spring-table", "missing.json"], "spring table"),
        (["springs", "--spring-table", "missing.json"], "spring table"),
    ],
)
def test_bad_input_is_one_line_on_stderr_and_exit_2(tmp_path, args, needle):
    out = station(*args, cwd=tmp_path)
    assert out.returncode == 2
    assert out.stdout == ""
    err = out.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0], out.stderr


def test_bad_profile_file_fails_before_any_output(tmp_path):
    good = tmp_path / "good.json"
    good.write_text(json.dumps({"points": [[0, 0], [0, 16.5]]}))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"points": [[0, 0], [0, 9], [0, 8], [0, 16.5]]}))
    out = station("estimate", str(good), str(bad), "--format", "json", cwd=tmp_path)
    assert out.returncode == 2 and out.stdout == ""
    assert "bad.json" in out.stderr and "increase strictly" in out.stderr


def test_springs_prints_both_tables_and_json():
    out = station("springs")
    assert out.returncode == 0
    assert "Table 1" in out.stdout and "Table 2" in out.stdout and "0.2226" in out.stdout
    js = json.loads(station("springs", "--json").stdout)
    assert js["schema"] == "station-spring-table" and len(js["side"]) == 16 and len(js["base"]) == 15


def test_examples_and_a_lab_spring_table(tmp_path):
    from station.model import springs

    table = springs.new_lab_table({1.2: springs.SpringEntry(0.3905, 1.0, n_samples=3)})
    path = springs.save_table(table, tmp_path / "lab.json")
    plain = station("estimate", "--example", "bump", "--format", "json")
    lab = station("estimate", "--example", "bump", "--format", "json", "--spring-table", str(path))
    assert plain.returncode == 0 and lab.returncode == 0, lab.stderr
    a, b = json.loads(plain.stdout), json.loads(lab.stdout)
    assert a["name"] == "bump" and a["k_side_n_per_mm"] == pytest.approx(0.222585)
    assert b["k_side_n_per_mm"] == pytest.approx(0.3905)
    assert max(b["forward_n"]) > max(a["forward_n"])
    bad = station("estimate", "--example", "nope")
    assert bad.returncode == 2 and "unknown --example" in bad.stderr


def test_a_double_sided_sandbox_export_brings_its_right_profile(tmp_path):
    export = {
        "case": "two", "sides": "DOUBLE",
        "profiles": {"left": {"points_us": [[0, 0], [0, 10], [1, 11.5], [0, 13], [0, 16.5]]},
                     "right": {"points_us": [[0, 0], [0, 8], [0.5, 9], [0, 10], [0, 16.5]]}},
    }
    path = tmp_path / "two.json"
    path.write_text(json.dumps(export))
    out = station("estimate", str(path), "--format", "json", "--detail")
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)
    assert sorted(obj["sides"]) == ["left", "right"]
    assert obj["sides"]["left"]["force_n"] != obj["sides"]["right"]["force_n"]


def test_corner_radius_and_averaging_options():
    sharp = station("estimate", "--example", "sawtooth", "--mode", "exact", "--corner-radius", "0", "--format", "json")
    rounded = station("estimate", "--example", "sawtooth", "--mode", "exact", "--average", "--format", "json")
    assert sharp.returncode == 0 and rounded.returncode == 0, sharp.stderr + rounded.stderr
    a, b = json.loads(sharp.stdout), json.loads(rounded.stdout)
    assert max(a["forward_n"]) > max(b["forward_n"])  # a sharp crest pushes harder
    bad = station("estimate", "--example", "sawtooth", "--corner-radius", "0.2")  # sandbox mode
    assert bad.returncode == 2 and "exact mode" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
