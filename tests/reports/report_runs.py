"""Small batches of real run files (RunWriter) whose curves follow the built-in estimate.

Each cut is the sandbox estimate of its mechanism scaled by a per-cut factor, with sensor
noise, driven through press/release cycles at 250 SPS; spring samples follow k x (x - onset).
Everything else (HDF5 files, loading, analysis, figures) is the real thing.
"""

import numpy as np

from station.model import generators
from station.model.estimator import estimate
from station.model.mechanism import Mechanism
from station.storage import RunWriter
from station.storage.layout import empty_rows

RATE_SPS = 250.0


def rig_identity(port="/dev/ttyACM0"):
    """The firmware identity a real rig reports, as the acquisition stores it in a run
    (``DeviceIdentity.to_json_dict()``; the firmware's own name and version)."""
    from station.acquire.client import AdcConfig, DeviceIdentity
    from station.firmware import protocol as wire

    config = AdcConfig(rate_sps=250, gain="2/3", channels="0,1,2", supply_every=1, period_ms=4, contact=True)
    return DeviceIdentity(firmware=wire.FIRMWARE_NAME, firmware_version=wire.FIRMWARE_VERSION,
                          protocol_version=wire.PROTOCOL_VERSION, board="trinket_m0", adc="ads1115",
                          adc_address="0x48", config=config, port=port).to_json_dict()


def cycles_of(travel_mm, cycles=2, speed_mm_s=5.0, rest_s=0.6):
    """Displacement, direction and stroke of press/release cycles with rests in between."""
    n_move = int(travel_mm / speed_mm_s * RATE_SPS)
    n_rest = int(rest_s * RATE_SPS)
    xs, ds, ss = [], [], []
    stroke = 0
    for _ in range(cycles):
        xs.append(np.zeros(n_rest)); ds.append(np.zeros(n_rest, int)); ss.append(np.full(n_rest, stroke))
        stroke += 1
        xs.append(np.linspace(0, travel_mm, n_move)); ds.append(np.ones(n_move, int)); ss.append(np.full(n_move, stroke))
        stroke += 1
        xs.append(np.linspace(travel_mm, 0, n_move)); ds.append(-np.ones(n_move, int)); ss.append(np.full(n_move, stroke))
    xs.append(np.zeros(n_rest)); ds.append(np.zeros(n_rest, int)); ss.append(np.full(n_rest, stroke))
    return np.concatenate(xs), np.concatenate(ds), np.concatenate(ss)


def write_run(runs_dir, *, sample, cut, batch, disp, force, direction, stroke, contact=None,
              mechanism=None, rig="mechanism", spring=None, operator="tester", status="ok",
              reason=""):
    rows = empty_rows(disp.size)
    rows["time_s"] = np.arange(disp.size) / RATE_SPS
    rows["seq"] = np.arange(disp.size)
    rows["force_n"] = force
    rows["disp_mm"] = disp
    rows["direction"] = direction
    rows["stroke"] = stroke
    if contact is not None:
        rows["contact"] = contact
    w = RunWriter.create(runs_dir, sample=sample, batch=batch, cut=cut, operator=operator,
                         mechanism=mechanism, rig=rig, spring=spring,
                         calibration={"force": {"sensor": "vernier-dfs", "method": "stock"}},
                         firmware=rig_identity(), source="rig:/dev/ttyACM0", durable=False)
    w.append(rows)
    w.close(status, reason)
    return w.path


def mechanism_batch(runs_dir, batch="b1", samples=("A", "B"), scales=(1.0, 0.98, 1.02), seed=0,
                    offset_mm=1.5):
    rng = np.random.default_rng(seed)
    profiles = {"A": generators.bump(), "B": generators.sawtooth(), "C": generators.detent()}
    paths = []
    for name in samples:
        mech = Mechanism(left=profiles.get(name, generators.bump()), symmetric=True)
        est = estimate(mech)
        for cut, scale in enumerate(scales, start=1):
            x, d, s = cycles_of(mech.travel_mm)
            curve = np.where(d >= 0, np.interp(x, est.d_mm, est.forward_n), np.interp(x, est.d_mm, est.reverse_n))
            f = scale * curve + rng.normal(0, 0.004, x.size)
            contact = ((x > 6.0) & (d == 1)) | ((x > 5.9) & (d == -1))
            paths.append(write_run(runs_dir, sample=name, cut=cut, batch=batch, disp=x + offset_mm,
                                   force=f, direction=d, stroke=s, contact=contact.astype(np.uint8),
                                   mechanism=mech))
    return paths


def spring_batch(runs_dir, batch="b1", kind="side", ks=(0.221, 0.224, 0.219), seed=1):
    rng = np.random.default_rng(seed)
    paths = []
    for cut, k in enumerate(ks, start=1):
        x, d, s = cycles_of(4.5, cycles=3)
        x = x - 0.3
        f = k * np.maximum(x - 0.15, 0) + rng.normal(0, 0.003, x.size)
        spring = {"kind": kind, "thickness_mm": 1.2} if kind == "side" else {"kind": kind, "width_mm": 20.0, "thickness_mm": 1.4}
        paths.append(write_run(runs_dir, sample=f"{kind} spring", cut=cut, batch=batch, disp=x, force=f,
                               direction=d, stroke=s, rig=f"{kind}-spring", spring=spring))
    return paths
