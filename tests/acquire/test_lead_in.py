"""A run that starts mid-stroke: the partial stroke is stored as lead-in, never counted as a cycle.

The virtual rig cycles on its own, so the acquisition starts wherever its hand happens to be;
the bench physics is mounted with its cycle phased so that the first sample the rig takes lands
mid-press or mid-release, however long the run takes to start.
"""

from __future__ import annotations

import numpy as np
import pytest

from station.acquire.acquisition import AcquisitionSettings, start_run
from station.acquire.calibration import Calibration
from station.acquire.client import RigClient
from station.acquire.segment import LEAD_IN, SegmentParams, Segmenter, segment
from station.acquire.transport import open_transport
from station.model.curves import rest_zero_mm
from station.reports.collect import cycle_bounds, run_arrays
from station.sim.physics import make_source
from station.storage import load_run
from station.storage.recovery import count_cycles

TIME_SCALE = 1.0  # the emulated firmware keeps its rate on a loaded machine
RATE_SPS = 250
BENCH = dict(rig="side-spring", seed=3, speed_mm_s=8.0, lead_in_s=0.0)


def phase_s(source, fraction: float, rising: bool) -> float:
    """Time into cycle 0 where the displacement crosses ``fraction`` of the stroke."""
    plan = source.plan
    level = plan.rest_mm + fraction * (plan.bottom_mm - plan.rest_mm)
    t = np.arange(0.0, source.period_s, 0.002)
    d = np.array([source.displacement_mm(x) for x in t])
    above = d > level
    cross = np.flatnonzero(above[1:] & ~above[:-1]) if rising else np.flatnonzero(~above[1:] & above[:-1])
    return float(t[cross[0] + 1])


class PhasedHand:
    """``source``'s hand, shifted in time so that the first conversion the rig makes (the
    firmware reads the ADC only to stream: the run's first sample) is ``at_s`` into cycle 0."""

    def __init__(self, source, at_s: float) -> None:
        self.source = source
        self.at_s = at_s
        self._shift_s: float | None = None

    def _hand_time_s(self, t_s: float) -> float:
        if self._shift_s is None:
            self._shift_s = self.source.cycle_start_s(0) + self.at_s - t_s
        return t_s + self._shift_s

    def pin_voltages(self, t_s: float):
        return self.source.pin_voltages(self._hand_time_s(t_s))

    def contact(self, t_s: float) -> bool:
        return self.source.contact(self._hand_time_s(t_s))


def record_from(rig_factory, tmp_path, *, fraction: float, rising: bool, cycles: int):
    rig = rig_factory(time_scale=TIME_SCALE)
    probe = make_source(**BENCH)
    at_s = phase_s(probe, fraction, rising)
    client = RigClient(open_transport(rig.path))
    try:
        client.identify()
        # Phase the hand's cycle so that the run's first sample falls at ``at_s`` into it.
        rig.mount(PhasedHand(make_source(**BENCH), at_s))
        acq = start_run(client, tmp_path, sample="mid", calibration=Calibration(), durable=False,
                        settings=AcquisitionSettings(cycles=cycles, rate_sps=RATE_SPS))
        result = acq.wait(timeout=30)
        assert result is not None, "the acquisition did not end"
    finally:
        client.close()
    ledger = rig.stop().to_json_dict()
    return probe.plan, result, load_run(result.path), ledger


def press_strokes(data):
    """(stroke number, first index, last index) of every labelled press."""
    press = data[data.direction == 1]
    return [(int(s), int(g.index[0]), int(g.index[-1])) for s, g in press.groupby("stroke")]


@pytest.mark.parametrize("fraction, rising", [(0.5, True), (0.5, False)], ids=["mid-press", "mid-release"])
def test_a_run_started_mid_stroke_records_n_complete_cycles(rig_factory, tmp_path, fraction, rising):
    plan, result, run, ledger = record_from(rig_factory, tmp_path, fraction=fraction, rising=rising, cycles=2)
    d = run.data
    x = d["disp_mm"].to_numpy()
    stroke_mm = plan.bottom_mm - plan.rest_mm
    assert x[0] > plan.rest_mm + 0.15 * stroke_mm, "precondition: the run must start mid-stroke"

    assert result.status == "ok" and result.cycles == 2 and run.meta["cycles"] == 2
    assert count_cycles(d["stroke"].to_numpy(), d["direction"].to_numpy()) == 2

    # Every sample the rig delivered is stored, lead-in included: nothing dropped.
    assert len(d) == ledger["delivered"] > 0 and np.all(np.diff(d["seq"]) == 1) and d["seq"].iloc[0] == 0

    # The lead-in opens the run, marked rest with the lead-in stroke number; it holds the
    # partial stroke. (A still moment inside it, such as the hold at the top of the release,
    # looks like rest and is labelled rest, stroke 0.)
    direction = d["direction"].to_numpy()
    lead = (d["stroke"] == LEAD_IN).to_numpy()
    first_press = int(np.argmax(direction == 1))
    lead_s = d["time_s"][lead]
    assert lead[0] and lead_s.max() - lead_s.min() > 0.2
    assert not lead[first_press:].any(), "lead-in samples after the first counted press"
    assert (direction[:first_press] == 0).all()
    # it starts where the hand was at the first sample: ``fraction`` of the stroke
    assert np.nanmax(x[lead]) > plan.rest_mm + (fraction - 0.1) * stroke_mm

    # Two counted presses, each a full stroke from rest, each followed by its release.
    presses = press_strokes(d)
    assert len(presses) >= 2 and presses[0][0] == 1
    for number, first, last in presses[:2]:
        assert x[first] - plan.rest_mm < SegmentParams().start_tolerance_mm + 0.1, "a press not from rest"
        assert np.nanmax(x[first:last + 1]) > plan.bottom_mm - 0.2
        release = d[(d.stroke == number + 1) & (d.direction == -1)]
        assert len(release) and release["disp_mm"].min() < plan.top_mm + 0.2

    # The analyses see the rest position, not the partial stroke, and two cycles.
    assert rest_zero_mm(x, d["direction"].to_numpy()) == pytest.approx(plan.rest_mm, abs=0.05)
    assert len(cycle_bounds(run_arrays(run))) == 2


def test_a_run_started_at_rest_has_no_partial_stroke():
    rate = 250.0
    t = np.arange(0.0, 9.0, 1 / rate)
    c = t % 3.0  # 0.8 s rest, 1 s press, 0.2 s dwell, 1 s release
    d = np.clip(np.where(c < 0.8, 0.0, np.where(c < 1.8, (c - 0.8) * 4.0,
                                                 np.where(c < 2.0, 4.0, (3.0 - c) * 4.0))), 0.0, 4.0)
    direction, stroke, cycles = segment(t, d)
    assert cycles == 3
    lead = stroke == LEAD_IN
    # only the still window that shows the slider is at rest
    assert lead.sum() == pytest.approx(SegmentParams().rest_s * rate, abs=2) and lead[0]
    first_press = int(np.argmax(direction == 1))
    assert stroke[first_press] == 1 and d[first_press] < 0.1


def test_held_half_pressed_then_let_go_is_lead_in():
    """Started with the slider held part-way (still long enough to look like rest), then let
    go: the hold and the release are lead-in; the first press from the real rest counts."""
    rate = 250.0
    hold = np.full(int(0.5 * rate), 2.0)
    let_go = np.linspace(2.0, 0.0, int(0.5 * rate))
    rest = np.zeros(int(0.5 * rate))
    press = np.linspace(0.0, 4.0, int(1.0 * rate))
    release = np.linspace(4.0, 0.0, int(1.0 * rate))
    d = np.concatenate([hold, let_go, rest, press, release, rest])
    t = np.arange(d.size) / rate
    direction, stroke, cycles = segment(t, d)
    assert cycles == 1
    first_press = int(np.argmax(direction == 1))
    assert d[first_press] < 0.1 and stroke[first_press] == 1
    assert (direction[: hold.size + let_go.size] == 0).all()
    lag = 10  # the release is seen once it has moved by the hysteresis
    assert (stroke[hold.size + lag: hold.size + let_go.size] == LEAD_IN).all()


def test_streaming_in_blocks_equals_whole_with_a_lead_in():
    rate = 250.0
    t = np.arange(0.0, 8.0, 1 / rate)
    d = 2.0 + 2.0 * np.sin(2 * np.pi * 0.5 * t)  # starts mid-stroke, no rest at all
    whole_dir, whole_stroke, whole_cycles = segment(t, d)
    seg = Segmenter()
    parts = [seg.label(t[i:i + 41], d[i:i + 41]) for i in range(0, t.size, 41)]
    assert np.array_equal(np.concatenate([p[0] for p in parts]), whole_dir)
    assert np.array_equal(np.concatenate([p[1] for p in parts]), whole_stroke)
    assert seg.cycles == whole_cycles == 3  # 4 periods: the first, partial, press is lead-in
    first_press = int(np.argmax(whole_dir == 1))
    assert d[first_press] < 0.2  # from the bottom of a release, with no rest in between
