"""station analyze / fit / compare: JSON keys, human output, one-line errors."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from station.cli import main

sys.path.insert(0, str(Path(__file__).parent.parent / "reports"))
from report_runs import cycles_of, mechanism_batch, spring_batch, write_run  # noqa: E402


def run_cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def mech_run(tmp_path):
    return mechanism_batch(tmp_path / "runs", samples=("A",), scales=(1.0,))[0]


@pytest.fixture
def spring_runs(tmp_path):
    return spring_batch(tmp_path / "runs")


def test_analyze_json_keys(capsys, mech_run):
    code, out, _ = run_cli(capsys, "analyze", str(mech_run), "--json", "--at", "5")
    assert code == 0
    d = json.loads(out)
    for key in ("peak_force_n", "peak_disp_mm", "n_samples", "press", "release", "hysteresis_nmm",
                "actuation", "release_point"):
        assert key in d
    assert d["press"][0] < d["press"][1] < d["release"][1]
    assert set(d["actuation"]) == {"disp_mm", "force_n"}
    # the fixture's switch closes at 6.0 mm from rest (rest recorded at 1.5 mm)
    assert d["actuation"]["disp_mm"] == pytest.approx(7.5, abs=0.05)
    assert d["release_point"]["disp_mm"] == pytest.approx(7.4, abs=0.05)
    assert d["force_at"][0]["force_n"] > 0


def test_analyze_human_output(capsys, mech_run):
    code, out, _ = run_cli(capsys, "analyze", str(mech_run))
    assert code == 0 and "peak force" in out and "actuation" in out


def test_analyze_an_import_from_another_lab(tmp_path, capsys):
    """A force-gauge CSV without profile or mechanism, with a contact column, via station import."""
    x = np.concatenate([np.linspace(0, 3, 301), np.linspace(3, 0, 301)])
    f = np.where(np.arange(x.size) < 301, 0.8 * np.sin(x) + 0.1 * x, 0.7 * np.sin(x))
    contact = np.concatenate([(np.linspace(0, 3, 301) >= 2.0), (np.linspace(3, 0, 301) >= 1.8)]).astype(int)
    csv_path = tmp_path / "other_lab.csv"
    lines = ["Displacement (mm),Force (N),Switch"]
    lines += [f"{a:.4f},{b:.5f},{c}" for a, b, c in zip(x, f, contact)]
    csv_path.write_text("\n".join(lines) + "\n")
    code, out, err = run_cli(capsys, "import", str(csv_path), "--contact-col", "Switch",
                             "--runs-dir", str(tmp_path / "runs"), "--sample", "lab-key")
    assert code == 0, err
    run_path = out.strip().splitlines()[-1]
    code, out, err = run_cli(capsys, "analyze", run_path, "--json")
    assert code == 0, err
    d = json.loads(out)
    i = int(np.argmax(f))
    assert d["peak_force_n"] == pytest.approx(f[i], abs=1e-4)
    assert d["peak_disp_mm"] == pytest.approx(x[i], abs=0.011)
    assert d["n_samples"] == x.size
    assert d["actuation"]["disp_mm"] == pytest.approx(2.0, abs=0.011)
    assert d["release_point"]["disp_mm"] == pytest.approx(1.79, abs=0.02)


def test_fit_json_per_run_and_summary(capsys, spring_runs):
    code, out, _ = run_cli(capsys, "fit", *map(str, spring_runs), "--json")
    assert code == 0
    d = json.loads(out)
    assert d["kind"] == "side" and d["n_runs"] == 3
    assert d["k_n_per_mm"] == pytest.approx(np.mean([0.221, 0.224, 0.219]), rel=0.01)
    assert d["factor"] == pytest.approx(d["k_n_per_mm"] / 0.3905, rel=0.01)
    assert d["summary"]["paper_factor"] == 0.57
    for r, k in zip(d["runs"], (0.221, 0.224, 0.219)):
        assert r["k_n_per_mm"] == pytest.approx(k, rel=0.01)
        assert r["r2"] > 0.99 and "factor" in r


def test_fit_with_fea_csv_and_slope(tmp_path, capsys, spring_runs):
    fea = tmp_path / "fea.csv"
    fea.write_text("Displacement (mm),Reaction Force (N)\n" + "".join(
        f"{d:.2f},{-0.5 * d:.4f}\n" for d in np.linspace(0, 5, 11)))
    code, out, _ = run_cli(capsys, "fit", str(spring_runs[0]), "--fea", str(fea), "--json")
    assert code == 0
    assert json.loads(out)["factor"] == pytest.approx(0.221 / 0.5, rel=0.01)
    code, out, _ = run_cli(capsys, "fit", str(spring_runs[0]), "--fea-slope", "0.4", "--json",
                           "--range", "1:3")
    r = json.loads(out)["runs"][0]
    assert r["factor"] == pytest.approx(0.221 / 0.4, rel=0.01)
    assert 1.0 <= r["range_mm"][0] and r["range_mm"][1] <= 3.0
    code, out, _ = run_cli(capsys, "fit", str(spring_runs[0]))
    assert code == 0 and "factor" in out and "0.57" in out


def test_fit_writes_a_lab_table(tmp_path, capsys, spring_runs):
    table = tmp_path / "lab.json"
    code, _, _ = run_cli(capsys, "fit", *map(str, spring_runs), "--table-out", str(table))
    assert code == 0
    from station.model.springs import load_table

    entry = load_table(table).side[1.2]
    assert entry.n_samples == 3 and entry.k_n_per_mm == pytest.approx(0.2213, rel=0.01)


def test_compare_json_metrics(capsys, mech_run):
    code, out, _ = run_cli(capsys, "compare", str(mech_run), "--json")
    assert code == 0
    d = json.loads(out)
    for key in ("rmse_n", "rmse_rel", "max_err_n", "max_err_at_mm", "gain", "offset_n", "extrema",
                "hysteresis_meas_nmm", "hysteresis_est_nmm", "sticking_meas_mm", "sticking_est_mm",
                "perceptible", "jnd", "release"):
        assert key in d
    assert d["rmse_rel"] < 0.02 and d["gain"] == pytest.approx(1.0, abs=0.02)
    assert d["jnd"]["weber"] == 0.1 and d["n_runs"] == 1
    code, out, _ = run_cli(capsys, "compare", str(mech_run), "--json", "--weber", "0.2")
    assert json.loads(out)["jnd"]["weber"] == 0.2


def test_compare_several_runs_and_human_output(tmp_path, capsys):
    paths = mechanism_batch(tmp_path / "r2", samples=("A",))
    code, out, _ = run_cli(capsys, "compare", *map(str, paths), "--json")
    d = json.loads(out)
    assert d["n_runs"] == 3 and len(d["runs"]) == 3
    code, out, _ = run_cli(capsys, "compare", str(paths[0]))
    assert code == 0 and "RMSE" in out and "hysteresis" in out


def test_compare_a_run_without_profile(tmp_path, capsys, spring_runs):
    code, _, err = run_cli(capsys, "compare", str(spring_runs[0]))
    assert code == 2 and err.count("\n") == 1 and "--profile" in err
    profile = tmp_path / "p.json"
    from station.model import generators
    from station.model.profile import save_profile

    save_profile(generators.bump(), profile)
    x, d, s = cycles_of(10.0)
    path = write_run(tmp_path / "runs", sample="noprof", cut=1, batch="x", disp=x, force=0.2 + 0.2 * x,
                     direction=d, stroke=s)
    code, out, err = run_cli(capsys, "compare", str(path), "--profile", str(profile), "--json")
    assert code == 0, err
    assert "rmse_n" in json.loads(out)


@pytest.mark.parametrize("command", ["analyze", "fit", "compare"])
def test_one_line_errors_for_bad_input(tmp_path, capsys, command):
    code, _, err = run_cli(capsys, command, str(tmp_path / "missing.h5"))
    assert code == 2 and err.count("\n") == 1 and "no such run file" in err
    junk = tmp_path / "junk.h5"
    junk.write_text("not a run")
    code, _, err = run_cli(capsys, command, str(junk))
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    code, _, err = run_cli(capsys, command, str(tmp_path))
    assert code == 2 and err.count("\n") == 1


def test_analyze_several_runs_is_one_json_object(tmp_path, capsys):
    paths = mechanism_batch(tmp_path / "r3", samples=("A",), scales=(1.0, 0.9))
    code, out, _ = run_cli(capsys, "analyze", *map(str, paths), "--json")
    d = json.loads(out)
    assert code == 0 and d["n_runs"] == 2 and d["runs"][0]["peak_force_n"] > d["runs"][1]["peak_force_n"]


def test_fit_a_run_that_names_no_spring_assumes_the_default(tmp_path, capsys):
    x, d, s = cycles_of(4.5, cycles=2)
    f = 0.57 * 0.3905 * np.maximum(x - 0.1, 0)
    path = write_run(tmp_path / "runs", sample="anon", cut=1, batch="x", disp=x, force=f,
                     direction=d, stroke=s)
    code, out, _ = run_cli(capsys, "fit", str(path), "--kind", "side", "--json")
    r = json.loads(out)["runs"][0]
    assert code == 0 and r["variant_assumed"] is True and r["factor"] == pytest.approx(0.57, abs=0.005)
    code, _, err = run_cli(capsys, "fit", str(path), "--kind", "side", "--table-out", str(tmp_path / "t.json"))
    assert code == 2 and "--thickness" in err
    code, out, _ = run_cli(capsys, "fit", str(path), "--kind", "side", "--thickness", "1.2",
                           "--table-out", str(tmp_path / "t.json"), "--json")
    assert code == 0 and json.loads(out)["runs"][0]["variant_assumed"] is False
