"""Calibration arithmetic, tare refusal and the TOML config round trip."""

from __future__ import annotations

import os

import numpy as np
import pytest

from station.acquire.calibration import (
    VOLTS_PER_COUNT, Calibration, DisplacementCalibration, ForceCalibration, tare,
    two_point_displacement, two_point_force,
)
from station.acquire.config import StationConfig, config_path
from station.errors import CalibrationError, ConfigError


def counts_for_volts(v):
    return np.round(np.asarray(v) / VOLTS_PER_COUNT).astype(int)


def test_vernier_stock_10n_reads_zero_at_2_5_v():
    cal = ForceCalibration.stock(range_n=10)
    assert cal.force_n(counts_for_volts(2.5)) == pytest.approx(0.0, abs=1e-3)
    assert cal.force_n(counts_for_volts(0.5)) == pytest.approx(9.8, abs=1e-3)
    assert VOLTS_PER_COUNT == pytest.approx(6.144 / 32768)


def test_vernier_50n_range_and_bad_range():
    cal = ForceCalibration.stock(range_n=50)
    assert cal.force_n(counts_for_volts(1.5)) == pytest.approx(61.25 - 24.5 * 1.5, abs=5e-3)
    with pytest.raises(CalibrationError, match="10 and 50"):
        ForceCalibration.stock(range_n=20)


def test_two_point_force_recovers_a_known_line():
    slope, intercept = -5.3, 13.0  # a sensor a little off its stock calibration
    v0 = (0 - intercept) / slope
    v1 = (0.5 * 9.80665 - intercept) / slope
    cal = two_point_force(counts_for_volts([v0] * 20), counts_for_volts([v1] * 20), 0.5)
    assert cal.slope_n_per_v == pytest.approx(slope, rel=2e-3)
    assert cal.intercept_n == pytest.approx(intercept, rel=2e-3)
    with pytest.raises(CalibrationError, match="barely changed"):
        two_point_force(counts_for_volts([v0] * 5), counts_for_volts([v0] * 5), 0.5)


def test_displacement_ratiometric_and_two_point():
    nominal = DisplacementCalibration()
    assert nominal.disp_mm(8000, 16000) == pytest.approx(30 * 0.5 - 5)
    assert np.isnan(nominal.disp_mm(100, 0))  # pot unplugged: no supply
    cal = two_point_displacement(0.2, 0.0, 0.6, 10.0)
    assert cal.disp_mm(0.4 * 20000, 20000) == pytest.approx(5.0)
    with pytest.raises(CalibrationError, match="same pot ratio"):
        two_point_displacement(0.3, 0.0, 0.3, 10.0)


def test_tare_accepts_quiet_and_refuses_noisy_with_numbers():
    rng = np.random.default_rng(0)
    quiet = 0.12 + rng.normal(0, 0.005, 200)
    result = tare(quiet)
    assert result.offset_n == pytest.approx(0.12, abs=0.002)
    cal = Calibration().with_tare(result.offset_n)
    assert cal.force_n(counts_for_volts(2.5)) == pytest.approx(-0.12, abs=0.003)
    with pytest.raises(CalibrationError, match=r"SD 0\.\d+ N"):
        tare(quiet + np.linspace(0, 1, 200))


def test_config_round_trip_and_env_path(tmp_path):
    assert config_path() == tmp_path / "station.toml"
    cfg = StationConfig.load()
    assert cfg.calibration().force.slope_n_per_v == -4.9  # defaults without a file
    cal = ForceCalibration(sensor="DFS-1234", slope_n_per_v=-5.0, intercept_n=12.4, method="two-point 1 kg")
    cfg = cfg.with_force(cal).with_displacement(two_point_displacement(0.1, 0, 0.5, 12, sensor="pot-A"))
    cfg.save()
    again = StationConfig.load()
    assert again.active_force == "DFS-1234" and again.force_calibration() == cal
    assert again.displacement_calibration().slope_mm == pytest.approx(30.0)
    assert again.force_calibration("vernier-dfs").slope_n_per_v == -4.9


def test_bad_config_is_a_config_error(tmp_path):
    path = tmp_path / "station.toml"
    path.write_text("[force\nbroken")
    with pytest.raises(ConfigError, match="cannot read"):
        StationConfig.load()
    path.write_text('[force.x]\nslope_n_per_v = -4.9\nbogus = 1\n')
    assert StationConfig.load().force_calibration("x").slope_n_per_v == -4.9
    assert os.environ["STATION_CONFIG"] == str(path)


@pytest.mark.parametrize("argv", [
    ["force", "--mass-kg", "1", "--zero-volts", "nan", "--loaded-volts", "0.5"],
    ["force", "--mass-kg", "nan", "--zero-volts", "2.5", "--loaded-volts", "0.5"],
    ["force", "--mass-kg", "inf", "--zero-volts", "2.5", "--loaded-volts", "0.5"],
    ["displacement", "--at", "0:nan", "--at", "20:0.8"],
    ["displacement", "--at", "inf:0.2", "--at", "20:0.8"],
])
def test_calibrations_from_numbers_that_are_not_numbers_are_refused(argv, tmp_path, monkeypatch, capsys):
    from station.cli import main

    config = tmp_path / "station.toml"
    monkeypatch.setenv("STATION_CONFIG", str(config))
    assert main(["calibrate", *argv]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not config.exists()  # nothing saved
