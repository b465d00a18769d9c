"""--tare waits for the force to settle (the slider coming to rest) before it refuses."""

from __future__ import annotations

import math

import pytest
from fake_rig import ConstantBench

from station.acquire.acquisition import measure_tare
from station.acquire.calibration import Calibration
from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.errors import CalibrationError


class SettlingBench(ConstantBench):
    """The force sensor swings (someone still holds the slider) until ``quiet_after_s``."""

    def __init__(self, quiet_after_s: float, *, t0_s: float = 0.0) -> None:
        super().__init__((2.4, 2.5, 5.0, 0.0))  # 2.4 V: +0.49 N on the stock calibration
        self.quiet_after_s = quiet_after_s
        self.t0_s = t0_s

    def pin_voltages(self, t_s: float):
        a0, a1, a2, a3 = self.volts
        if t_s - self.t0_s < self.quiet_after_s:
            a0 += 0.2 * math.sin(2 * math.pi * 3.0 * t_s)
        return (a0, a1, a2, a3)


def _client(rig):
    client = RigClient(open_transport(rig.path))
    client.identify()
    return client


def test_tare_waits_for_the_force_to_settle(rig_factory):
    rig = rig_factory(ConstantBench())
    with _client(rig) as client:
        rig.mount(SettlingBench(1.0, t0_s=rig.now_s()))
        with pytest.raises(CalibrationError, match="not quiet"):
            measure_tare(client, Calibration(), window_s=0.3)  # no waiting: refused
        rig.mount(SettlingBench(1.0, t0_s=rig.now_s()))
        calibration, result = measure_tare(client, Calibration(), window_s=0.3, wait_s=3.0)
    assert result.offset_n == pytest.approx(12.25 - 4.9 * 2.4, abs=0.005)
    assert calibration.tare_n == result.offset_n


def test_tare_still_refuses_a_force_that_never_settles(rig_factory):
    rig = rig_factory(ConstantBench())
    with _client(rig) as client:
        rig.mount(SettlingBench(1e9))
        with pytest.raises(CalibrationError, match="waited 0.8 s"):
            measure_tare(client, Calibration(), window_s=0.3, wait_s=0.8)
