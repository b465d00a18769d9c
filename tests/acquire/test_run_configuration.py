"""A run does not inherit the ADC set-up an earlier session left on the rig: the station's
calibrations assume gain 2/3 and channels 0-2."""

from __future__ import annotations

import numpy as np
from fake_rig import ConstantBench

from station.acquire.acquisition import AcquisitionSettings, start_run
from station.acquire.calibration import Calibration
from station.acquire.client import RigClient
from station.acquire.transport import open_transport
from station.storage import load_run


def test_a_run_resets_what_an_earlier_session_configured(rig_factory, tmp_path):
    rig = rig_factory(ConstantBench((2.0, 1.5, 5.0, 0.0)))
    with RigClient(open_transport(rig.path)) as other:  # e.g. someone's experiment
        other.identify()
        other.configure(rate_sps=8, gain=1, channels="0", period_ms=200)
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        acq = start_run(client, tmp_path, sample="s", calibration=Calibration(),
                        settings=AcquisitionSettings(duration_s=0.5, rate_sps=860), durable=False)
        result = acq.wait(timeout=20)
    assert result is not None and result.status == "ok", result
    run = load_run(result.path)
    adc = run.meta["firmware"]["adc"]
    assert (adc["gain"], adc["channels"], adc["rate_sps"], adc["period_ms"]) == ("2/3", "012", 860, 0)
    assert abs(run.data["force_n"].mean() - (12.25 - 4.9 * 2.0)) < 0.01  # gain 2/3 counts
    assert abs(run.data["disp_mm"].mean() - (30 * 0.3 - 5)) < 0.05  # the wiper was read
    # free running, not 8 SPS with a 200 ms period (in run time: a starved rig sends fewer)
    assert len(run.data) > 5 and np.median(np.diff(run.data["time_s"])) < 0.05


def test_a_run_without_a_rate_keeps_the_rate_chosen_for_it(rig_factory, tmp_path):
    rig = rig_factory(ConstantBench())
    with RigClient(open_transport(rig.path)) as client:
        client.identify()
        client.configure(rate_sps=250, gain=1)  # the app sets the rate when it connects
        acq = start_run(client, tmp_path, sample="s", calibration=Calibration(),
                        settings=AcquisitionSettings(duration_s=0.3), durable=False)
        result = acq.wait(timeout=20)
    adc = load_run(result.path).meta["firmware"]["adc"]
    assert (adc["rate_sps"], adc["gain"]) == (250, "2/3")
