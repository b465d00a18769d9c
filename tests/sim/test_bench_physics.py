"""The virtual bench's physics: truth, reproducibility, spring and mechanism forces, sensors, switch."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest

from station.errors import SimulationError
from station.model import generators, springs
from station.model.mechanism import Mechanism
from station.sim.mechanics import CutTruth
from station.sim.physics import make_source, mechanism_tables
from station.sim.sensors import force_to_volts, volts_to_force

TIMES = np.linspace(0.0, 20.0, 997)


def _voltages(source, times=TIMES):
    return np.array([source.pin_voltages(t) for t in times])


def _tare(data, until_s=0.9):
    return data["force_n"] - data["force_n"][data["time_s"] < until_s].mean()


def _press_release(data):
    """Masks of the press (moving in) and release (moving out) samples of the sampled data."""
    velocity = np.gradient(data["disp_mm"], data["time_s"])
    return velocity > 1.0, velocity < -1.0


def _slope(x, y):
    return float(np.polyfit(x, y, 1)[0])


# --- reproducibility ---------------------------------------------------------------------------

@pytest.mark.parametrize("rig", ["side-spring", "base-spring", "mechanism"])
def test_same_seed_and_cut_give_the_same_bench(rig):
    a = make_source(rig, seed=7, cut=2)
    b = make_source(rig, seed=7, cut=2)
    assert a.truth() == b.truth()
    # read b backwards: values depend on the time only, not on the order of reads
    np.testing.assert_array_equal(_voltages(a), _voltages(b, TIMES[::-1])[::-1])
    assert [a.contact(t) for t in TIMES] == [b.contact(t) for t in TIMES]


@pytest.mark.parametrize("rig", ["side-spring", "base-spring", "mechanism"])
def test_different_cuts_and_seeds_differ(rig):
    one, two, other_seed = make_source(rig, cut=1), make_source(rig, cut=2), make_source(rig, seed=1, cut=1)
    for key in ("k_n_per_mm", "factor", "kerf_mm"):
        assert one.truth()[key] != two.truth()[key]
        assert one.truth()[key] != other_seed.truth()[key]
    assert not np.allclose(_voltages(one)[:, 0], _voltages(two)[:, 0])


def test_truth_is_json_and_has_the_agreed_keys():
    for rig in ("side-spring", "base-spring", "mechanism"):
        truth = json.loads(json.dumps(make_source(rig, seed=3, cut=1).truth()))
        for key in ("rig", "seed", "cut", "k_n_per_mm", "factor", "friction", "kerf_mm", "fea_slope_n_per_mm",
                    "sensors", "contact", "motion", "mount_offset_mm", "stroke_mm"):
            assert key in truth, (rig, key)
        assert truth["rig"] == rig and truth["seed"] == 3 and truth["cut"] == 1
    mech = make_source("mechanism", seed=3).truth()
    assert {"side", "base", "mechanism"} <= set(mech)
    assert mech["mechanism"]["kerf_mm"] == mech["kerf_mm"]


def test_the_truth_dict_cannot_be_changed_from_outside():
    source = make_source("side-spring")
    source.truth()["k_n_per_mm"] = -1.0
    assert source.truth()["k_n_per_mm"] > 0


# --- per-cut truth ----------------------------------------------------------------------------

def test_cut_factors_scatter_like_the_papers():
    cuts = [CutTruth.draw(np.random.default_rng([0, i])) for i in range(2000)]
    side = np.array([c.side_factor for c in cuts])
    base = np.array([c.base_factor for c in cuts])
    assert abs(side.mean() - 0.57) < 0.003 and 0.015 < side.std() < 0.025
    assert abs(base.mean() - 0.49) < 0.001 and 0.004 < base.std() < 0.006
    kerf = np.array([c.kerf_mm for c in cuts])
    assert kerf.min() >= 0.05 and kerf.max() <= 0.15
    friction = np.array([c.friction for c in cuts])
    assert abs(friction.mean() - 0.21) < 0.003 and friction.std() > 0.01


@pytest.mark.parametrize("thickness", [1.0, 1.2, 1.5, 1.6, 2.0, 2.5])
def test_side_spring_truth_is_fea_slope_times_factor(thickness):
    truth = make_source("side-spring", side_thickness_mm=thickness, cut=2).truth()
    assert truth["fea_slope_n_per_mm"] == pytest.approx(springs.side_fea_slope(thickness))
    assert truth["k_n_per_mm"] == pytest.approx(springs.side_fea_slope(thickness) * truth["factor"])
    assert truth["spring"]["thickness_mm"] == thickness


@pytest.mark.parametrize("width, thickness", [(16, 1.0), (20, 1.4), (24, 1.8), (16, 1.8)])
def test_base_spring_truth_is_fea_slope_times_factor(width, thickness):
    truth = make_source("base-spring", base_width_mm=width, base_thickness_mm=thickness).truth()
    assert truth["k_n_per_mm"] == pytest.approx(springs.base_fea_slope(width, thickness) * truth["factor"])
    assert abs(truth["factor"] - 0.49) < 0.02


def test_mechanism_truth_names_side_and_base_springs():
    mech = Mechanism(left=generators.bump(), side_thickness_mm=1.4, base_width_mm=16.0, base_thickness_mm=1.2)
    truth = make_source("mechanism", mechanism=mech, cut=3).truth()
    assert truth["k_n_per_mm"] == pytest.approx(springs.side_fea_slope(1.4) * truth["factor"])
    assert truth["base"]["k_n_per_mm"] == pytest.approx(springs.base_fea_slope(16.0, 1.2) * truth["base"]["factor"])
    assert truth["factor"] == truth["side"]["factor"] != springs.SIDE_FACTOR
    assert truth["mechanism"]["side_factor"] == truth["factor"]
    assert truth["mechanism"]["base_factor"] == truth["base"]["factor"]
    no_base = make_source("mechanism", mechanism=Mechanism(left=generators.bump(), base_spring=False)).truth()
    assert no_base["base"] is None


def test_overrides_fix_the_truth():
    truth = make_source("mechanism", side_factor=0.6, base_factor=0.5, kerf_mm=0.1, friction=0.2).truth()
    assert (truth["factor"], truth["base"]["factor"], truth["kerf_mm"], truth["friction"]) == (0.6, 0.5, 0.1, 0.2)


# --- spring rigs: what the station will measure -------------------------------------------------

@pytest.mark.parametrize(
    "rig, variant",
    [
        ("side-spring", {"side_thickness_mm": 1.0}),
        ("side-spring", {"side_thickness_mm": 2.5}),
        ("base-spring", {"base_width_mm": 24.0, "base_thickness_mm": 1.0}),
        ("base-spring", {"base_width_mm": 20.0, "base_thickness_mm": 1.4}),
    ],
)
def test_spring_rig_is_linear_and_its_slope_is_the_true_k(rig, variant, sampler):
    source = make_source(rig, seed=11, cut=1, cycles=1, **variant)
    truth = source.truth()
    data = sampler(source, 0.0, source.cycle_start_s(1))
    force, disp = _tare(data), data["disp_mm"]
    press, release = _press_release(data)
    rated = truth["rated_deflection_mm"]
    linear = (disp > truth["onset_mm"] + 0.4) & (disp < truth["onset_mm"] + 0.9 * rated)
    k = truth["k_n_per_mm"]
    k_press = _slope(disp[press & linear], force[press & linear])
    k_release = _slope(disp[release & linear], force[release & linear])
    assert k_press == pytest.approx(k, rel=0.012)
    assert k_release == pytest.approx(k, rel=0.012)
    assert k_release < k_press  # material hysteresis
    assert (k_press + k_release) / 2 == pytest.approx(k, rel=0.008)
    fit = np.polyfit(disp[press & linear], force[press & linear], 1)
    residual = force[press & linear] - np.polyval(fit, disp[press & linear])
    assert residual.std() < 0.012  # white noise (0.005 N) plus quantization and tremor, no curvature
    assert force[press & linear].max() < 10.0


def test_three_cuts_give_their_factors_within_a_hundredth(sampler):
    for cut in (1, 2, 3):
        source = make_source("side-spring", seed=5, cut=cut, cycles=1, side_thickness_mm=1.2)
        truth = source.truth()
        data = sampler(source, 0.0, source.cycle_start_s(1))
        force, disp = _tare(data), data["disp_mm"]
        press, _ = _press_release(data)
        linear = press & (disp > 0.6) & (disp < 3.6)
        factor = _slope(disp[linear], force[linear]) / truth["fea_slope_n_per_mm"]
        assert abs(factor - truth["factor"]) < 0.01


def test_spring_rig_has_onset_and_stiffens_past_its_rated_deflection():
    source = make_source("side-spring", seed=2, cut=1)
    truth, law = source.truth(), source.law
    k, onset = truth["k_n_per_mm"], truth["onset_mm"]
    x = np.array([onset - 0.1, onset, onset + 1.0, onset + 2.0, onset + 4.0, onset + 4.4])
    elastic = law.elastic_n(x)
    assert elastic[0] == 0.0 and 0.0 < elastic[1] < 0.02 * k
    assert elastic[3] - elastic[2] == pytest.approx(k)
    assert (elastic[5] - elastic[4]) / 0.4 > 1.05 * k
    assert truth["stroke_mm"] > onset + truth["rated_deflection_mm"]


def test_a_stiff_base_spring_stroke_stays_inside_the_sensor_range(sampler):
    source = make_source("base-spring", base_width_mm=16.0, base_thickness_mm=1.8, cycles=1)
    truth = source.truth()
    assert truth["stroke_mm"] < 10.0
    data = sampler(source, 0.0, source.cycle_start_s(1))
    assert _tare(data).max() == pytest.approx(9.0, abs=0.1)
    assert data["volts"][:, 0].min() > 0.5  # above the Vernier's -10 N... +10 N output floor


# --- mechanism rig ----------------------------------------------------------------------------

def _mech(**kw):
    return Mechanism(left=generators.bump(), **kw)


@pytest.mark.parametrize(
    "mechanism",
    [
        Mechanism(left=generators.bump()),
        Mechanism(left=generators.sawtooth(), symmetric=True, base_spring=False),
        Mechanism(left=generators.wave(), right=generators.detent(), side_thickness_mm=1.5),
    ],
    ids=["bump", "sawtooth-double-no-base", "wave-detent"],
)
def test_mechanism_forces_track_the_exact_model_of_the_true_cut(mechanism, sampler):
    source = make_source("mechanism", mechanism=mechanism, seed=4, cut=1, cycles=1, speed_mm_s=10.0)
    truth = source.truth()
    true_mech = Mechanism.from_dict(truth["mechanism"])
    d, conservative, friction = mechanism_tables(true_mech, truth["friction"], 0.05)
    data = sampler(source, 0.0, source.cycle_start_s(1), rate_sps=500.0)
    force = _tare(data)  # the stock calibration, tared on the lead-in
    disp = np.array([source.displacement_mm(t) for t in data["time_s"]])  # the pot is tested apart
    press, release = _press_release({"disp_mm": disp, "time_s": data["time_s"]})
    inside = (disp > 0.3) & (disp < 9.7)
    forward = np.interp(disp, d, conservative + friction)
    reverse = np.interp(disp, d, conservative - friction)
    # allowed: friction variation along the stroke (5 % SD), guide friction, sensor noise and drift
    allowance = 2 * 0.05 * np.sqrt(np.mean(friction**2)) + truth["guide_friction_n"] + 0.01
    press_err = (force - forward)[press & inside]
    release_err = (force - reverse)[release & inside]
    assert np.sqrt(np.mean(press_err**2)) < allowance
    assert np.sqrt(np.mean(release_err**2)) < allowance
    # the effects are really there: the measured curve is not the model's to within the noise
    assert np.sqrt(np.mean(press_err**2)) > 0.005
    # and it is a loop: press above release by about twice the friction
    near = np.abs(disp - 5.0) < 0.1
    gap = force[press & near].mean() - force[release & near].mean()
    expected = 2 * (np.interp(5.0, d, friction) + truth["guide_friction_n"])
    assert gap == pytest.approx(expected, rel=0.25, abs=0.02)


def test_mechanism_truth_is_not_the_estimators_default():
    truths = [make_source("mechanism", mechanism=_mech(base_spring=False), cut=c).truth() for c in range(1, 7)]
    assert all(t["kerf_mm"] > 0 and t["friction"] != 0.21 for t in truths)
    truth = next(t for t in truths if abs(t["factor"] - springs.SIDE_FACTOR) > 0.01)  # one SD away: about 60 %
    _, cons_true, _ = mechanism_tables(Mechanism.from_dict(truth["mechanism"]), truth["friction"], 0.05)
    _, cons_nominal, _ = mechanism_tables(_mech(base_spring=False), 0.21, 0.05)
    assert np.max(np.abs(cons_true - cons_nominal)) > 0.03 * np.max(np.abs(cons_nominal))


def test_dwell_holds_the_press_friction_and_rest_carries_no_load():
    source = make_source("mechanism", mechanism=_mech(), seed=1, cycles=1)
    plan, start = source.plan, source.cycle_start_s(0)
    t_bottom = start + plan.rest_s + (plan.bottom_mm - plan.rest_mm) / plan.speed_mm_s + 0.2
    d = np.array([source.displacement_mm(t) for t in np.linspace(t_bottom, t_bottom + 0.1, 11)])
    assert np.all(np.abs(d - plan.bottom_mm) < 0.02)
    law = source.law
    pressed = float(law.force_n(np.array([plan.bottom_mm]), np.array([1.0]))[0])
    released = float(law.force_n(np.array([plan.bottom_mm]), np.array([-1.0]))[0])
    held = source.force_n(t_bottom + 0.05)
    assert abs(held - pressed) < 0.3 * (pressed - released)
    assert source.force_n(0.5) == 0.0  # lead-in
    assert source.force_n(start + 0.3) == 0.0  # rest of the first cycle
    assert source.cycle_index(source.cycle_start_s(1) + 0.1) is None  # cycles=1: then rest
    assert source.force_n(source.cycle_start_s(3)) == 0.0


# --- sensors ------------------------------------------------------------------------------------

def test_vernier_stock_calibration_round_trips():
    assert force_to_volts(0.0) == pytest.approx(2.5)
    assert force_to_volts(9.8) == pytest.approx(0.5)
    for f in (-9.0, -1.0, 0.0, 0.3, 5.0, 9.9):
        assert volts_to_force(force_to_volts(f)) == pytest.approx(f)
    assert force_to_volts(100.0) == 0.0 and force_to_volts(-100.0) == 5.0


def test_sensor_noise_offset_and_pot_supply_at_rest(sampler):
    source = make_source("side-spring", seed=9, lead_in_s=5.0)
    truth = source.truth()
    data = sampler(source, 0.0, 4.9, rate_sps=500.0)
    noise = data["force_n"].std()
    assert 0.003 < noise < 0.008  # 0.005 N white noise plus ADC quantization
    assert data["force_n"].mean() == pytest.approx(truth["sensors"]["force"]["offset_n"], abs=0.003)
    supply = data["volts"][:, 2]
    assert supply.mean() == pytest.approx(truth["sensors"]["pot"]["supply_v"], abs=0.001)
    assert 0.001 < supply.std() < 0.004  # the ripple
    # ratiometric: the nominal calibration reads the rest position within the pot's nonlinearity
    assert data["disp_mm"].mean() == pytest.approx(truth["motion"]["rest_mm"], abs=0.06)
    assert np.all(np.abs(data["volts"][:, 3]) < 0.002)


def test_force_offset_drifts_slowly():
    source = make_source("side-spring", seed=9, lead_in_s=3600.0)
    means = [np.mean([volts_to_force(source.pin_voltages(t0 + i * 0.004)[0]) for i in range(250)])
             for t0 in (0.0, 60.0, 120.0, 300.0)]
    spread = max(means) - min(means)
    assert 0.001 < spread < 3 * source.truth()["sensors"]["force"]["drift_n"]


def test_pot_nominal_mapping_is_within_its_nonlinearity(sampler):
    source = make_source("mechanism", mechanism=_mech(), seed=6, cycles=1)
    truth = source.truth()
    times = np.linspace(source.cycle_start_s(0), source.cycle_start_s(1), 400)
    true_d = np.array([source.displacement_mm(t) for t in times])
    volts = np.array([source.pin_voltages(t) for t in times])
    read_d = 30.0 * volts[:, 1] / volts[:, 2] - 5.0
    error = read_d - true_d - truth["mount_offset_mm"]
    full_scale_mm = truth["sensors"]["pot"]["travel_mm"] * truth["sensors"]["pot"]["nonlinearity"]
    assert np.max(np.abs(error)) < full_scale_mm + 0.01  # the S-curve plus ripple/noise
    assert np.max(np.abs(error)) > 0.2 * full_scale_mm  # and the S-curve is really there


# --- contact switch ------------------------------------------------------------------------------

def test_contact_switch_closes_past_actuation_with_hysteresis():
    source = make_source("mechanism", mechanism=_mech(), seed=8, cycles=2)
    truth = source.truth()
    act, rel = truth["contact"]["actuation_mm"], truth["contact"]["release_mm"]
    assert act - rel == pytest.approx(0.1)
    times = np.arange(0.0, source.cycle_start_s(2), 0.001)
    closed = np.array([source.contact(t) for t in times])
    disp = np.array([source.displacement_mm(t) for t in times])
    assert not closed[0] and not closed[-1]
    edges = np.flatnonzero(np.diff(closed.astype(int)))
    assert len(edges) == 4  # one close and one open per cycle, no chatter
    for i in edges:
        if closed[i + 1]:
            assert disp[i + 1] >= act - 0.002
        else:
            assert disp[i + 1] <= rel + 0.002
    assert np.all(~closed[disp < rel - 0.002]) and np.all(closed[disp > act + 0.002])


# --- configuration --------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"rig": "press"}, "unknown rig"),
        ({"cut": 0}, "cut"),
        ({"seed": -1}, "seed"),
        ({"speed_mm_s": 0.0}, "speed_mm_s"),
        ({"colour": "red"}, "unknown virtual-rig option"),
        ({"rig": "side-spring", "side_thickness_mm": 1.55}, "no spring family"),
        ({"rig": "base-spring", "base_width_mm": 30.0}, "outside the table"),
        ({"actuation_mm": 12.0}, "contact switch"),
    ],
)
def test_bad_configurations_are_simulation_errors(kwargs, words):
    with pytest.raises(SimulationError, match=words):
        make_source(**kwargs)


def test_the_mechanism_rig_refuses_something_that_is_no_mechanism():
    with pytest.raises(SimulationError, match="Mechanism, a Profile"):
        make_source("mechanism", mechanism="bump.json")


def test_a_mechanism_dict_mounts_like_the_mechanism():
    mech = _mech(side_thickness_mm=1.4)
    assert make_source("mechanism", mechanism=mech.to_dict()).truth() == make_source("mechanism", mechanism=mech).truth()


def test_forces_beyond_the_sensor_range_are_flagged():
    stiff = _mech(base_width_mm=16.0, base_thickness_mm=1.8)  # (10 + 1) mm x 0.93 N/mm
    assert any("beyond the sensor" in w for w in make_source("mechanism", mechanism=stiff).truth()["warnings"])
    assert make_source("mechanism", mechanism=_mech()).truth()["warnings"] == []


# --- concurrency and speed -------------------------------------------------------------------------

def test_reads_from_many_threads_agree():
    source = make_source("mechanism", mechanism=_mech(), seed=12)
    times = np.linspace(0.0, 60.0, 3000)  # many cycles: the cache is built and evicted concurrently
    expected = _voltages(make_source("mechanism", mechanism=_mech(), seed=12), times)
    results: dict[int, np.ndarray] = {}

    def read(n):
        results[n] = np.array([source.pin_voltages(t) for t in (times if n % 2 else times[::-1])])

    threads = [threading.Thread(target=read, args=(n,)) for n in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for n, values in results.items():
        np.testing.assert_array_equal(values if n % 2 else values[::-1], expected)


def test_pin_voltages_speed_benchmark(capsys):
    source = make_source("mechanism", mechanism=_mech(), seed=0)
    source.pin_voltages(2.0)  # first cycle table
    started = time.perf_counter()
    for i in range(10_000):
        source.pin_voltages(2.0 + i * 0.0004)
    per_call_us = (time.perf_counter() - started) / 10_000 * 1e6
    started = time.perf_counter()
    source.pin_voltages(source.cycle_start_s(50) + 0.1)
    cycle_ms = (time.perf_counter() - started) * 1e3
    with capsys.disabled():
        print(f"\n[bench] pin_voltages: {per_call_us:.2f} us/call over 10,000 calls; "
              f"a new cycle table: {cycle_ms:.1f} ms")
    assert per_call_us > 0


# --- the station's own fit recovers the truth (issue 5's acceptance, on bench data) ---------------

@pytest.mark.parametrize(
    "rig, variant",
    [("side-spring", {"side_thickness_mm": 1.0}), ("side-spring", {"side_thickness_mm": 2.0}),
     ("base-spring", {"base_width_mm": 24.0, "base_thickness_mm": 1.0}),
     ("base-spring", {"base_width_mm": 16.0, "base_thickness_mm": 1.8})],
)
def test_the_station_fit_recovers_k_and_factor_from_three_cuts(rig, variant, sampler):
    fit = pytest.importorskip("station.model.fit")
    for cut in (1, 2, 3):
        source = make_source(rig, seed=21, cut=cut, cycles=1, **variant)
        truth = source.truth()
        data = sampler(source, 0.0, source.cycle_start_s(1))
        force = _tare(data)
        press, _ = _press_release(data)
        linear_mm = (0.4, 0.9 * truth["rated_deflection_mm"])  # past the toe, before the bottom-out
        result = fit.fit_spring(data["disp_mm"][press], force[press], fit_range_mm=linear_mm,
                                fea_slope_n_per_mm=truth["fea_slope_n_per_mm"])
        assert result.k_n_per_mm == pytest.approx(truth["k_n_per_mm"], rel=0.02), cut
        assert abs(result.factor - truth["factor"]) < 0.01, cut
