"""`station sim` in a subprocess on its own pty, checked with `station probe` in another."""

from __future__ import annotations

import json
import signal
import subprocess

from fake_rig import check_against_ledger, read_dump, station_command


def run_station(*args: str, timeout_s: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(station_command(*args), capture_output=True, text=True, timeout=timeout_s)


def test_probe_under_faults_accepts_only_sent_samples_and_counts_missing_exactly(sim_factory, tmp_path):
    sim = sim_factory(faults="drop=0.01,corrupt=0.01,garbage=0.005", seed=5)
    dump = tmp_path / "samples.csv"
    result = run_station("probe", sim.path, "--samples", "1500", "--dump", str(dump))
    assert result.returncode == 0, result.stderr
    identity_line, summary_line = result.stdout.strip().splitlines()
    identity = json.loads(identity_line)
    assert identity["firmware"] == "station-rig" and identity["protocol_version"] == 1
    assert identity["adc"]["gain"] == "2/3"
    summary = json.loads(summary_line)
    for key in ("received", "corrupt", "gaps", "missing", "rate_sps"):
        assert key in summary
    ledger = sim.stop()
    rows = read_dump(dump)
    check = check_against_ledger(rows, ledger)
    assert check.unmatched == () and check.not_delivered == ()
    assert summary["received"] == len(rows) >= 1500
    assert summary["missing"] == check.lost_on_wire > 0
    assert summary["received"] + summary["missing"] == check.sent
    assert summary["corrupt"] > 0 and summary["missing_exact"] is True
    assert summary["rate_sps"] > 50


def test_probe_refuses_a_foreign_device_in_one_line(sim_factory):
    sim = sim_factory(faults="foreign=repl")
    result = run_station("probe", sim.path)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1
    assert "not a station rig" in result.stderr and "console" in result.stderr


def test_probe_on_a_missing_port_is_a_one_line_error(tmp_path):
    result = run_station("probe", str(tmp_path / "ttyACM9"))
    assert result.returncode == 2
    assert result.stderr.strip() == f"error: no such serial port: {tmp_path / 'ttyACM9'}"


def test_sim_ends_cleanly_on_sigterm_and_writes_ledger_and_truth(sim_factory, tmp_path):
    truth = tmp_path / "truth.json"
    sim = sim_factory("--truth", str(truth), seed=2)
    sim.proc.send_signal(signal.SIGTERM)
    assert sim.proc.wait(15) == 0
    ledger = sim.stop()
    assert ledger["frames"] == [] and ledger["boots"] == 1
    assert json.loads(truth.read_text())["k_n_per_mm"] > 0


def test_sim_rejects_a_bad_fault_spec_in_one_line():
    result = run_station("sim", "--rig", "side-spring", "--faults", "drop=lots")
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and "drop" in result.stderr


def test_sim_puts_the_device_at_a_chosen_path(sim_factory, tmp_path):
    link = tmp_path / "rig"
    sim = sim_factory("--link", str(link), ledger=False)
    assert sim.path == str(link) and link.is_symlink()
    result = run_station("probe", str(link))
    assert result.returncode == 0 and json.loads(result.stdout)["firmware"] == "station-rig"
    sim.stop()
    assert not link.exists()
