"""``station calibrate``: stock, two-point from values, and guided two-point on the virtual rig."""

from __future__ import annotations

import subprocess
import sys

import pytest
from fake_rig import ConstantBench, station_command

from station.acquire.config import StationConfig
from station.cli import main


def test_show_and_stock_and_two_point_from_values(capsys):
    assert main(["calibrate", "force", "--sensor", "DFS-7", "--range", "50"]) == 0
    assert StationConfig.load().force_calibration().slope_n_per_v == -24.5
    assert main(["calibrate", "force", "--mass-kg", "1", "--zero-volts", "2.5", "--loaded-volts", "2.1"]) == 0
    cal = StationConfig.load().force_calibration("DFS-7")
    assert cal.range_n == 50 and cal.slope_n_per_v == pytest.approx(-9.80665 / 0.4, rel=1e-3)
    assert main(["calibrate", "show"]) == 0
    out = capsys.readouterr().out
    assert "DFS-7" in out and "two-point 1 kg" in out


@pytest.mark.parametrize("argv,message", [
    (["calibrate", "displacement", "--at", "0"], "exactly two"),
    (["calibrate", "displacement", "--at", "0:x", "--at", "2:0.5"], "MM:RATIO"),
    (["calibrate", "force", "--zero-volts", "2.5"], "--mass-kg"),
    (["calibrate", "force", "--mass-kg", "1", "--zero-volts", "2.5", "--loaded-volts", "2.5"], "barely changed"),
])
def test_bad_calibrations_are_one_line_errors(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_guided_displacement_two_point_on_the_virtual_rig(rig_factory):
    rig = rig_factory(ConstantBench(volts=(2.5, 1.0, 5.0, 0.0)))
    proc = subprocess.Popen(
        station_command("calibrate", "displacement", "--sensor", "pot-X", "--at", "0", "--at", "20",
                        "--port", rig.path, "--window", "0.3"),
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1,
    )
    for wiper_v in (1.0, 4.0):  # slider at 0 mm, then at 20 mm
        prompt = proc.stderr.read(1)
        while not prompt.endswith("press Enter: "):
            prompt += proc.stderr.read(1)
        rig.mount(ConstantBench(volts=(2.5, wiper_v, 5.0, 0.0)))
        proc.stdin.write("\n")
        proc.stdin.flush()
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    cal = StationConfig.load().displacement_calibration("pot-X")
    # ratios 0.2 and 0.8 -> 20 mm over 0.6 of the track
    assert cal.slope_mm == pytest.approx(20 / 0.6, rel=0.01)
    assert cal.disp_mm(0.2 * 26000, 26000) == pytest.approx(0.0, abs=0.1)
