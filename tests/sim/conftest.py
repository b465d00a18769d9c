"""Fixtures for the bench-physics tests: sampling a source like the ADC would, nominal calibrations."""

from __future__ import annotations

import importlib.util
import sys
import types

import numpy as np
import pytest

LSB_V = 6.144 / 32768  # ADS1115 at gain 2/3


def _install_stand_in_estimator() -> None:
    """Until station.model.estimator exists: a crude exact-mode stand-in (tests only).

    Side force ~ k_side x (preload + u at the apex) x profile slope, friction ~ mu x that normal
    load, base (d + preload) x k_base. Only the shape of the contract matters here.
    """
    from station.model import springs

    def estimate(mech, *, mode="sandbox", step_mm=0.2, friction=None, table=None):
        d = np.round(np.arange(0.0, mech.travel_mm + 1e-9, step_mm), 9)
        pts = mech.left.array
        s_apex = 6.78762 + d
        u = np.interp(s_apex - mech.kerf_mm * 0, pts[:, 1], pts[:, 0]) - mech.kerf_mm
        slope = np.gradient(u, d) if d.size > 1 else np.zeros_like(d)
        k_side = springs.side_fea_slope(mech.side_thickness_mm) * mech.side_factor
        normal = k_side * np.maximum(1.0 + u, 0.0)
        sides = 2 if mech.sides == "double" else 1
        side = sides * normal * np.sin(np.arctan(slope))
        fric = sides * normal * (0.2 if friction is None else friction)
        base = np.zeros_like(d)
        if mech.base_spring:
            base = (d + mech.base_preload_mm) * springs.base_fea_slope(
                mech.base_width_mm, mech.base_thickness_mm) * mech.base_factor
        return types.SimpleNamespace(d_mm=d, forward_n=base + side + fric, reverse_n=base + side - fric, base_n=base)

    module = types.ModuleType("station.model.estimator")
    module.estimate = estimate
    module.STAND_IN = True
    sys.modules["station.model.estimator"] = module


def _exact_mode_available() -> bool:
    if importlib.util.find_spec("station.model.estimator") is None:
        return False
    try:
        from station.model import generators
        from station.model.estimator import estimate
        from station.model.mechanism import Mechanism

        estimate(Mechanism(left=generators.flat()), mode="exact", step_mm=1.0)
    except ImportError:
        return False
    return True


if not _exact_mode_available():
    _install_stand_in_estimator()


def sample(source, t0_s: float, t1_s: float, rate_sps: float = 250.0) -> dict[str, np.ndarray]:
    """Read the source like the firmware: A0, A1, A2 quantized as the ADS1115 at gain 2/3 would,
    converted with the nominal calibrations of docs/virtual-rig.md."""
    times = np.arange(t0_s, t1_s, 1.0 / rate_sps)
    volts = np.array([source.pin_voltages(t) for t in times])
    counts = np.round(volts / LSB_V)
    force = 12.25 - 4.9 * counts[:, 0] * LSB_V
    disp = 30.0 * counts[:, 1] / counts[:, 2] - 5.0
    contact = np.array([source.contact(t) for t in times])
    return {"time_s": times, "force_n": force, "disp_mm": disp, "contact": contact, "volts": volts}


@pytest.fixture
def sampler():
    return sample
