"""The virtual bench: what the ADS1115's inputs see while a hand presses a specimen on the rig.

A *source* (:class:`BenchSource`) answers, for any rig time ``t_s`` (s, the host supervisor
clock of the virtual rig):

- :meth:`BenchSource.pin_voltages` — volts at A0..A3: A0 the Vernier force sensor's 0-5 V
  output, A1 the slide pot's wiper, A2 the pot supply, A3 unused (about 0 V);
- :meth:`BenchSource.contact` — the key tester's copper-tape switch (closed past actuation);
- :meth:`BenchSource.truth` — the JSON-able ground truth of this specimen, cut and bench.

Everything expensive (the model's exact FD tables, one cycle of motion, friction state, switch
state and slow sensor terms on a 1 ms grid) is computed once per mount or once per cycle and
cached; a read is two table interpolations plus white-noise lookups. Reads are thread-safe, and
a (seed, cut, specimen) always gives the same source: the same truth, motion and noise.
See docs/virtual-rig.md for the physics and the nominal calibrations.
"""

from __future__ import annotations

import functools
import json
import math
import threading
import zlib
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Mapping

import numpy as np

from station.errors import SimulationError, StationError
from station.sim import mechanics, motion, sensors
from station.sim.mechanics import CutTruth, MechanismLaw, SpringLaw
from station.sim.motion import GRID_S, StrokePlan, Tremor
from station.sim.sensors import ForceSensorModel, NoiseTable, PotModel

RIGS = ("mechanism", "side-spring", "base-spring")

SIDE_RATED_MM = 4.0
"""Side springs: the paper's maximum deflection; the side rig's default stroke goes 0.5 mm past."""
BASE_RATED_MM = 10.0
"""Base springs: the FEA's compression (Table 2 is the reaction at 10 mm / 10); the base rig's
default stroke stops there (a longer ``stroke_mm`` shows the bottom-out)."""
SENSOR_RANGE_N = 10.0
MAX_SPRING_FORCE_N = 9.0
"""Spring rigs shorten their stroke so the peak stays inside the sensor's ±10 N range."""

RIG_SPEED_MM_S = {"mechanism": 5.0, "side-spring": 2.0, "base-spring": 4.0}
"""Default probe speeds: about 6 s per cycle on every rig, slower over the short spring strokes."""

_STREAMS = {"cut": 1, "sensor": 2, "noise": 3, "tremor": 4, "cycle": 5}


@dataclass(frozen=True)
class BenchConfig:
    """How the virtual bench is set up and driven (mm, s, N, V). All fields are JSON-able."""

    rig: str = "mechanism"
    """"mechanism", "side-spring" or "base-spring"."""
    seed: int = 0
    cut: int = 1
    """The N-th laser cut of this profile or spring (1-based)."""
    speed_mm_s: float | None = None
    """Probe speed while moving; None: the rig's default (RIG_SPEED_MM_S)."""
    dwell_s: float = 0.3
    """Hold at the bottom and at the top of each stroke."""
    rest_s: float = 0.7
    """Unloaded rest at the start of each cycle."""
    lead_in_s: float = 1.0
    """Unloaded time before the first cycle (for a tare)."""
    cycles: int | None = None
    """Number of press/release cycles, then rest forever; None repeats forever."""
    t0_s: float | None = 0.0
    """Rig time at which the lead-in starts (mount time); None: the hand rests until
    :meth:`BenchSource.start_cycles` (the demo bench starts it on the first recorded sample)."""
    stroke_mm: float | None = None
    """Deepest displacement; default: the mechanism's travel, 4.5 mm (side), 10 mm (base)."""
    jitter_mm: float = 0.005
    """RMS of the hand tremor while the hand drives the probe."""
    speed_spread: float = 0.03
    """Relative SD of the hand speed per move."""
    side_thickness_mm: float | None = None
    """Side-spring rig: ring thickness T (Table 1); default the mechanism's, else 1.2."""
    base_width_mm: float | None = None
    """Base-spring rig: width W (Table 2); default the mechanism's, else 20."""
    base_thickness_mm: float | None = None
    """Base-spring rig: thickness T (Table 2); default the mechanism's, else 1.4."""
    actuation_mm: float | None = None
    """Nominal actuation point of the contact switch; default 60 % of the stroke."""
    contact_hysteresis_mm: float = 0.1
    force_noise_n: float = 0.005
    force_drift_n: float = 0.01
    pot_nonlinearity: float = 0.001
    supply_v: float = 5.0
    table_step_mm: float = 0.05
    """Displacement step of the model's exact estimate behind a mechanism's force tables."""
    side_factor: float | None = None
    """Override this cut's true side factor (default: drawn around 0.57, SD 0.02)."""
    base_factor: float | None = None
    """Override this cut's true base factor (default: drawn around 0.49, SD 0.005)."""
    kerf_mm: float | None = None
    """Override this cut's kerf offset (default: drawn in 0.05-0.15 mm)."""
    friction: float | None = None
    """Override this cut's mean friction coefficient (default: drawn around 0.21, SD 0.015)."""

    def __post_init__(self) -> None:
        if self.rig not in RIGS:
            raise SimulationError(f"unknown rig {self.rig!r}; choose one of {', '.join(RIGS)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SimulationError(f"seed must be a non-negative integer, got {self.seed!r}")
        if isinstance(self.cut, bool) or not isinstance(self.cut, int) or self.cut < 1:
            raise SimulationError(f"cut must be a positive integer (1 = first cut), got {self.cut!r}")
        if self.cycles is not None and (not isinstance(self.cycles, int) or self.cycles < 0):
            raise SimulationError(f"cycles must be a non-negative integer or None, got {self.cycles!r}")
        for name in ("speed_mm_s", "table_step_mm", "supply_v"):
            value = getattr(self, name)
            if value is None and name == "speed_mm_s":
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise SimulationError(f"{name} must be a positive number, got {value!r}")
        for name in ("dwell_s", "rest_s", "lead_in_s", "jitter_mm", "speed_spread", "contact_hysteresis_mm",
                     "force_noise_n", "force_drift_n", "pot_nonlinearity"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise SimulationError(f"{name} must be a non-negative number, got {value!r}")
        if self.t0_s is not None and not (
            isinstance(self.t0_s, (int, float)) and not isinstance(self.t0_s, bool) and math.isfinite(self.t0_s)
        ):
            raise SimulationError(f"t0_s must be a number of seconds or None, got {self.t0_s!r}")
        if self.speed_spread > 0.2:
            raise SimulationError("speed_spread above 0.2 is not a steady hand")
        if self.stroke_mm is not None and not 0 < self.stroke_mm <= 25:
            raise SimulationError(f"stroke must be in (0, 25] mm, got {self.stroke_mm!r}")
        if self.pot_nonlinearity > 0.02:
            raise SimulationError("pot nonlinearity above 2 % of full scale is a broken pot")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def make_source(
    rig: str = "mechanism",
    mechanism: Any = None,
    seed: int = 0,
    cut: int = 1,
    speed_mm_s: float | None = None,
    dwell_s: float = 0.3,
    cycles: int | None = None,
    **options: Any,
) -> "BenchSource":
    """Build the bench for one mount: rig kind, specimen, and this cut's truth.

    ``mechanism`` is a :class:`station.model.mechanism.Mechanism` (or a Profile, mounted as a
    single-sided mechanism with the default springs, or a ``Mechanism.to_dict()``); None mounts
    a default bump mechanism.
    For spring rigs it only supplies the default spring variant. ``options`` are the other
    :class:`BenchConfig` fields. Raises :class:`SimulationError` for a bad configuration.
    """
    names = {f.name for f in fields(BenchConfig)}
    unknown = sorted(set(options) - names)
    if unknown:
        raise SimulationError(f"unknown virtual-rig option(s): {', '.join(unknown)}")
    config = BenchConfig(rig=rig, seed=seed, cut=cut, speed_mm_s=speed_mm_s, dwell_s=dwell_s, cycles=cycles, **options)
    return build_source(config, mechanism)


def build_source(config: BenchConfig, mechanism: Any = None) -> "BenchSource":
    """:func:`make_source` from a ready :class:`BenchConfig`."""
    try:
        if config.rig == "mechanism":
            return _mechanism_source(config, _as_mechanism(mechanism))
        return _spring_source(config, mechanism)
    except SimulationError:
        raise
    except StationError as exc:
        raise SimulationError(f"cannot mount this specimen: {exc}") from exc


def _as_mechanism(mechanism: Any) -> Any:
    from station.model.mechanism import Mechanism
    from station.model.profile import Profile

    if mechanism is None:
        from station.model import generators

        return Mechanism(left=generators.bump(), name="bump")
    if isinstance(mechanism, Profile):
        return Mechanism(left=mechanism)
    if isinstance(mechanism, Mapping):
        return Mechanism.from_dict(mechanism)
    if isinstance(mechanism, Mechanism):
        return mechanism
    raise SimulationError(
        f"the mechanism rig needs a Mechanism, a Profile or a mechanism dict, not {type(mechanism).__name__}"
    )


def _rng(config: BenchConfig, key: int, stream: str, *extra: int) -> np.random.Generator:
    return np.random.default_rng([config.seed, config.cut, key, _STREAMS[stream], *extra])


def _specimen_key(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


def _draw_cut(config: BenchConfig, key: int) -> CutTruth:
    cut = CutTruth.draw(_rng(config, key, "cut"))
    overrides = {
        name: getattr(config, name)
        for name in ("side_factor", "base_factor", "kerf_mm", "friction")
        if getattr(config, name) is not None
    }
    for name, value in overrides.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise SimulationError(f"{name} must be a non-negative number, got {value!r}")
    return replace(cut, **overrides)


def mechanism_tables(true_mechanism: Any, friction: float, step_mm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(d_mm, conservative_n, friction_n) from the model's exact estimator, computed once per mount.

    The estimator gives press (forward) and release (reverse) curves; their mean is the
    springs-and-profile force, half their difference the friction at ``friction``. Results are
    cached (read-only arrays): re-mounting the same cut costs nothing.
    """
    try:
        hash(true_mechanism)
    except TypeError:  # an unhashable mechanism: compute without the cache
        return _exact_tables.__wrapped__(true_mechanism, float(friction), float(step_mm))
    return _exact_tables(true_mechanism, float(friction), float(step_mm))


@functools.lru_cache(maxsize=32)
def _exact_tables(true_mechanism: Any, friction: float, step_mm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from station.model.estimator import estimate

    est = estimate(true_mechanism, mode="exact", step_mm=step_mm, friction=friction)
    d = np.asarray(est.d_mm, dtype=float)
    forward = np.asarray(est.forward_n, dtype=float)
    reverse = np.asarray(est.reverse_n, dtype=float)
    if d.size < 2 or not (np.all(np.isfinite(forward)) and np.all(np.isfinite(reverse))):
        label = getattr(true_mechanism, "label", "this mechanism")
        raise SimulationError(f"the estimator gave no usable curve for {label}")
    tables = (d, (forward + reverse) / 2.0, np.maximum((forward - reverse) / 2.0, 0.0))
    for table in tables:
        table.flags.writeable = False
    return tables


def _mechanism_source(config: BenchConfig, nominal: Any) -> "BenchSource":
    from station.model import springs

    key = _specimen_key("mechanism:" + json.dumps(nominal.to_dict(), sort_keys=True, default=str))
    cut = _draw_cut(config, key)
    true_mech = replace(nominal, side_factor=cut.side_factor, base_factor=cut.base_factor, kerf_mm=cut.kerf_mm)
    d, conservative, friction = mechanism_tables(true_mech, cut.friction, config.table_step_mm)
    law = MechanismLaw(d, conservative, friction * cut.friction_scale(d), cut.guide_friction_n)
    stroke = nominal.travel_mm if config.stroke_mm is None else min(config.stroke_mm, nominal.travel_mm)
    plan = _plan(config, rest_mm=-mechanics.SEAT_MM, bottom_mm=stroke)

    side_fea = springs.side_fea_slope(nominal.side_thickness_mm)
    side = {
        "thickness_mm": nominal.side_thickness_mm,
        "fea_slope_n_per_mm": side_fea,
        "factor": cut.side_factor,
        "k_n_per_mm": side_fea * cut.side_factor,
    }
    base = None
    if nominal.base_spring:
        base_fea = springs.base_fea_slope(nominal.base_width_mm, nominal.base_thickness_mm)
        base = {
            "width_mm": nominal.base_width_mm,
            "thickness_mm": nominal.base_thickness_mm,
            "preload_mm": nominal.base_preload_mm,
            "fea_slope_n_per_mm": base_fea,
            "factor": cut.base_factor,
            "k_n_per_mm": base_fea * cut.base_factor,
        }
    specimen = {
        "spring_kind": "side",
        "k_n_per_mm": side["k_n_per_mm"],
        "fea_slope_n_per_mm": side_fea,
        "factor": cut.side_factor,
        "friction": cut.friction,
        "friction_along_stroke_sd": mechanics.FRICTION_ALONG_STROKE,
        "guide_friction_n": cut.guide_friction_n,
        "kerf_mm": cut.kerf_mm,
        "side": side,
        "base": base,
        "mechanism": true_mech.to_dict(),
        "force_table": {"mode": "exact", "step_mm": config.table_step_mm},
        "seat_mm": mechanics.SEAT_MM,
    }
    return BenchSource(config, law, plan, cut, specimen, pot_zero_offset_mm=cut.mount_offset_mm, key=key,
                       limit_mm=nominal.travel_mm)


def _spring_source(config: BenchConfig, mechanism: Any) -> "BenchSource":
    from station.model import springs

    if config.rig == "side-spring":
        thickness = config.side_thickness_mm or getattr(mechanism, "side_thickness_mm", None) or 1.2
        springs.side_family(thickness)  # a thickness between families matches no spring that can be cut
        fea = springs.side_fea_slope(thickness)
        variant: dict[str, Any] = {"thickness_mm": thickness}
        key = _specimen_key(f"side-spring:T={thickness:.4f}")
        rated, default_stroke = SIDE_RATED_MM, SIDE_RATED_MM + 0.5
        cut = _draw_cut(config, key)
        factor = cut.side_factor
    else:
        width = config.base_width_mm or getattr(mechanism, "base_width_mm", None) or 20.0
        thickness = config.base_thickness_mm or getattr(mechanism, "base_thickness_mm", None) or 1.4
        fea = springs.base_fea_slope(width, thickness)
        variant = {"width_mm": width, "thickness_mm": thickness}
        key = _specimen_key(f"base-spring:W={width:.4f},T={thickness:.4f}")
        rated, default_stroke = BASE_RATED_MM, BASE_RATED_MM
        cut = _draw_cut(config, key)
        factor = cut.base_factor
    k = fea * factor
    law = SpringLaw(k_n_per_mm=k, onset_mm=cut.onset_mm, rated_mm=rated)
    stroke = default_stroke if config.stroke_mm is None else config.stroke_mm
    peak = float(law.elastic_n(np.array([stroke]))[0]) * (1 + law.hysteresis)
    if peak > MAX_SPRING_FORCE_N:
        # find the stroke where the press force reaches the limit (the law is monotonic)
        xs = np.linspace(cut.onset_mm, stroke, 4001)
        stroke = float(xs[np.searchsorted(law.elastic_n(xs) * (1 + law.hysteresis), MAX_SPRING_FORCE_N) - 1])
    plan = _plan(config, rest_mm=-0.3, bottom_mm=stroke)
    specimen = {
        "spring_kind": "side" if config.rig == "side-spring" else "base",
        "k_n_per_mm": k,
        "fea_slope_n_per_mm": fea,
        "factor": factor,
        "friction": 0.0,
        "kerf_mm": cut.kerf_mm,
        "spring": {**variant, "fea_slope_n_per_mm": fea, "factor": factor, "k_n_per_mm": k},
        "onset_mm": cut.onset_mm,
        "toe_mm": law.toe_mm,
        "rated_deflection_mm": rated,
        "stiffening_per_mm": law.stiffening_per_mm,
        "hysteresis_fraction": law.hysteresis,
    }
    return BenchSource(config, law, plan, cut, specimen, pot_zero_offset_mm=0.0, key=key, limit_mm=None)


def _plan(config: BenchConfig, *, rest_mm: float, bottom_mm: float) -> StrokePlan:
    try:
        return StrokePlan(
            rest_mm=rest_mm, top_mm=0.0, bottom_mm=bottom_mm,
            speed_mm_s=config.speed_mm_s or RIG_SPEED_MM_S[config.rig],
            dwell_s=config.dwell_s, rest_s=config.rest_s, lead_in_s=config.lead_in_s,
            speed_spread=config.speed_spread,
        )
    except ValueError as exc:
        raise SimulationError(f"impossible stroke: {exc}") from exc


@dataclass(frozen=True, eq=False)
class CycleTable:
    """One cycle on the 1 ms grid: displacement, noise-free A0 volts, pot ratio, switch state."""

    start_s: float
    disp_mm: list[float]
    force_n: list[float]
    a0_v: list[float]
    ratio: list[float]
    contact: bytes


class BenchSource:
    """The bench for one mount (see the module docstring). Build it with :func:`make_source`."""

    _CACHE_CYCLES = 6

    def __init__(
        self,
        config: BenchConfig,
        law: MechanismLaw | SpringLaw,
        plan: StrokePlan,
        cut: CutTruth,
        specimen: dict[str, Any],
        *,
        pot_zero_offset_mm: float,
        key: int,
        limit_mm: float | None,
    ) -> None:
        self.config = config
        self.law = law
        self.plan = plan
        self._key = key
        self._limit_mm = limit_mm
        srng = _rng(config, key, "sensor")
        self.force_sensor = ForceSensorModel(
            offset_n=float(np.clip(srng.normal(0.0, 0.03), -0.1, 0.1)),
            noise_n=config.force_noise_n,
            drift_n=config.force_drift_n,
            drift_periods_s=(97.0, 331.0, 1201.0),
            drift_phases=tuple(float(p) for p in srng.uniform(0, 2 * math.pi, 3)),
        )
        self.pot = PotModel(
            travel_mm=sensors.POT_TRAVEL_MM,
            zero_mm=sensors.POT_ZERO_MM + pot_zero_offset_mm,
            nonlinearity=config.pot_nonlinearity,
            supply_v=float(config.supply_v + np.clip(srng.normal(0.0, 0.02), -0.06, 0.06)),
            ripple_v=0.003,
            ripple_hz=100.0,
            noise_v=0.0003,
        )
        self._a3_v = float(srng.uniform(0.0001, 0.0004))
        nrng = _rng(config, key, "noise")
        volts_per_n = 1.0 / -sensors.VERNIER_SLOPE_N_PER_V
        self._noise_a0 = NoiseTable(nrng, scale=config.force_noise_n * volts_per_n)
        self._noise_a1 = NoiseTable(nrng, scale=self.pot.noise_v)
        self._noise_a2 = NoiseTable(nrng, scale=self.pot.noise_v)
        self._noise_a3 = NoiseTable(nrng, bits=12, scale=0.0001)
        self._tremor = Tremor.draw(_rng(config, key, "tremor"), config.jitter_mm)
        nominal_act = 0.6 * plan.bottom_mm if config.actuation_mm is None else config.actuation_mm
        self._close_mm = nominal_act + cut.actuation_offset_mm
        self._open_mm = self._close_mm - config.contact_hysteresis_mm
        if not (plan.top_mm < self._open_mm and self._close_mm < plan.bottom_mm):
            raise SimulationError(
                f"the contact switch must actuate inside the stroke (0-{plan.bottom_mm:g} mm), "
                f"not at {self._close_mm:g} mm"
            )
        self.period_s = plan.period_s
        self._start_s = math.inf if config.t0_s is None else config.t0_s + config.lead_in_s
        self._rest_disp = plan.rest_mm
        self._rest_ratio = float(self.pot.ratio(np.array([plan.rest_mm]))[0])
        self._rest_force = float(law.force_n(np.array([plan.rest_mm]), np.array([-1.0]))[0])
        self._cache: dict[int, CycleTable] = {}
        self._lock = threading.Lock()
        self._two_pi_ripple = 2.0 * math.pi * self.pot.ripple_hz
        self._truth = self._make_truth(cut, specimen)
        self._truth["warnings"] = self._range_warnings()

    # --- the interface the emulated ADS1115 reads -------------------------------------------
    def pin_voltages(self, t_s: float) -> tuple[float, float, float, float]:
        """Volts at A0..A3 at rig time t_s (s): force output, pot wiper, pot supply, unused."""
        found = self._locate(t_s)
        if found is None:
            a0 = self._rest_a0(t_s)
            ratio = self._rest_ratio
        else:
            table, i, frac = found
            a0_lo, r_lo = table.a0_v[i], table.ratio[i]
            a0 = a0_lo + (table.a0_v[i + 1] - a0_lo) * frac
            ratio = r_lo + (table.ratio[i + 1] - r_lo) * frac
        a0 = min(max(a0 - self._noise_a0.at(t_s), sensors.VERNIER_OUTPUT_MIN_V), sensors.VERNIER_OUTPUT_MAX_V)
        supply = self.pot.supply_v + self.pot.ripple_v * math.sin(self._two_pi_ripple * t_s)
        return (
            a0,
            supply * ratio + self._noise_a1.at(t_s),
            supply + self._noise_a2.at(t_s),
            self._a3_v + self._noise_a3.at(t_s),
        )

    def contact(self, t_s: float) -> bool:
        """The key tester's switch at rig time t_s: closed past actuation, open below release."""
        found = self._locate(t_s)
        if found is None:
            return False
        table, i, frac = found
        return bool(table.contact[i + 1 if frac >= 0.5 else i])

    def start_cycles(self, t0_s: float) -> bool:
        """Start the lead-in of a source made with ``t0_s=None`` at rig time ``t0_s`` (s);
        the cycles follow it. Only the first call counts: True if this one started them."""
        with self._lock:
            if math.isfinite(self._start_s):
                return False
            self._start_s = float(t0_s) + self.config.lead_in_s
            self._truth["motion"].update(t0_s=float(t0_s), first_cycle_s=self._start_s)
            self._truth["config"]["t0_s"] = float(t0_s)
            return True

    def truth(self) -> dict[str, Any]:
        """The ground truth (a fresh JSON-able dict; see docs/virtual-rig.md for every key)."""
        return json.loads(json.dumps(self._truth))

    # --- noise-free views, for tests and demos ----------------------------------------------
    def displacement_mm(self, t_s: float) -> float:
        """True probe displacement from displacement zero (mm) at t_s."""
        found = self._locate(t_s)
        if found is None:
            return self._rest_disp
        table, i, frac = found
        return table.disp_mm[i] + (table.disp_mm[i + 1] - table.disp_mm[i]) * frac

    def force_n(self, t_s: float) -> float:
        """True force on the probe (N) at t_s, before any sensor error."""
        found = self._locate(t_s)
        if found is None:
            return self._rest_force
        table, i, frac = found
        return table.force_n[i] + (table.force_n[i + 1] - table.force_n[i]) * frac

    def cycle_index(self, t_s: float) -> int | None:
        """Which press/release cycle t_s falls in (0-based), None during lead-in or after the last."""
        if t_s < self._start_s:
            return None
        k = int((t_s - self._start_s) // self.period_s)
        if self.config.cycles is not None and k >= self.config.cycles:
            return None
        return k

    def cycle_start_s(self, k: int) -> float:
        return self._start_s + k * self.period_s

    # --- internals ---------------------------------------------------------------------------
    def _locate(self, t_s: float) -> tuple[CycleTable, int, float] | None:
        k = self.cycle_index(t_s)
        if k is None:
            return None
        table = self._cache.get(k)
        if table is None:
            table = self._cycle(k)
        pos = (t_s - table.start_s) / GRID_S
        i = int(pos)
        last = len(table.a0_v) - 2
        if i > last:
            i = last
        return table, i, pos - i

    def _cycle(self, k: int) -> CycleTable:
        with self._lock:
            table = self._cache.get(k)
            if table is None:
                table = self._build_cycle(k)
                if len(self._cache) >= self._CACHE_CYCLES:
                    del self._cache[next(iter(self._cache))]  # oldest first: the clock only moves on
                self._cache[k] = table
            return table

    def _build_cycle(self, k: int) -> CycleTable:
        start = self.cycle_start_s(k)
        factors = self.plan.draw_speed_factors(_rng(self.config, self._key, "cycle", k))
        commanded, envelope = motion.cycle_positions(self.plan, factors)
        times = start + np.arange(commanded.size) * GRID_S
        disp = commanded + envelope * self._tremor.at(times)
        if self._limit_mm is not None:
            disp = np.minimum(disp, self._limit_mm)
        z = mechanics.dahl_state(disp)
        force = self.law.force_n(disp, z)
        measured = force + self.force_sensor.offset_at(times)
        return CycleTable(
            start_s=start,
            disp_mm=disp.tolist(),
            force_n=force.tolist(),
            a0_v=sensors.force_to_volts_array(measured).tolist(),
            ratio=self.pot.ratio(disp).tolist(),
            contact=mechanics.contact_states(disp, self._close_mm, self._open_mm),
        )

    def _range_warnings(self) -> list[str]:
        x = np.linspace(self.plan.rest_mm, self.plan.bottom_mm, 2001)
        peak = float(max(np.max(np.abs(self.law.force_n(x, np.ones_like(x)))),
                         np.max(np.abs(self.law.force_n(x, -np.ones_like(x))))))
        if peak > SENSOR_RANGE_N:
            return [f"the force reaches {peak:.2f} N, beyond the sensor's ±{SENSOR_RANGE_N:g} N range"]
        return []

    def _rest_a0(self, t_s: float) -> float:
        offset = float(self.force_sensor.offset_at(np.array([t_s]))[0])
        return sensors.force_to_volts(self._rest_force + offset)

    def _make_truth(self, cut: CutTruth, specimen: dict[str, Any]) -> dict[str, Any]:
        config = self.config
        truth: dict[str, Any] = {
            "schema": "station-virtual-rig-truth",
            "version": 1,
            "rig": config.rig,
            "seed": config.seed,
            "cut": config.cut,
            "specimen_key": self._key,
        }
        truth.update(specimen)
        truth.update(
            {
                "mount_offset_mm": self.pot.zero_mm - sensors.POT_ZERO_MM,
                "stroke_mm": self.plan.bottom_mm,
                "motion": {**self.plan.to_dict(), "jitter_mm": config.jitter_mm, "cycles": config.cycles,
                           "t0_s": config.t0_s,
                           "first_cycle_s": self._start_s if math.isfinite(self._start_s) else None},
                "contact": {"actuation_mm": self._close_mm, "release_mm": self._open_mm},
                "sensors": {
                    "force": self.force_sensor.to_dict(),
                    "pot": self.pot.to_dict(),
                    "a3_v": self._a3_v,
                },
                "nominal_calibration": {
                    "force": "force_n = 12.25 - 4.9 * volts(A0)",
                    "displacement": "disp_mm = 30 * A1/A2 - 5",
                },
                "config": config.to_dict(),
            }
        )
        return truth
