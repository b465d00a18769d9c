"""The demo bench: the virtual rig in this process, and the "hand" that mounts each cut.

:class:`VirtualBench` starts :class:`station.sim.rig.VirtualRig` (the real firmware on a pty)
and, when the workflow mounts a sample, swaps in that cut's bench physics from
:func:`station.sim.physics.make_source`: the N-th laser cut of the profile, at rest until the
recording stores its first sample (:meth:`VirtualBench.start_hand`), then, after a short
lead-in, pressed and released until the recording has its cycles and stops (as a technician
presses again when the station has not counted a press). Starting on the recording, not on the
mount, keeps the whole of every cycle in the run however long the tare and the file creation
take on a busy machine; pressing until the recording stops keeps a cycle that a starved process
did not sample (the rig's clock is the wall's) from leaving the recording waiting for a press
that never comes.
"""

from __future__ import annotations

from dataclasses import dataclass

#: a brisk but human pace for the interactive demo (one cycle of 10 mm in about 3.5 s)
APP_PACE = dict(speed_mm_s=10.0, dwell_s=0.2, rest_s=0.5, lead_in_s=1.2)
#: the headless demo's pace: a fast hand, on a rig clock running faster than the wall
HEADLESS_PACE = dict(speed_mm_s=25.0, dwell_s=0.05, rest_s=0.3, lead_in_s=1.5)


@dataclass
class VirtualBench:
    """Owns one virtual rig. ``time_scale`` > 1 runs the rig's clock faster than the wall."""

    seed: int = 0
    time_scale: float = 1.0
    faults: str | None = None
    pace: dict | None = None

    def __post_init__(self) -> None:
        self.rig = None
        self.pace = dict(self.pace or APP_PACE)
        self._let_go = None
        self._source = None
        """What is mounted now (a hand waiting for :meth:`start_hand`, or a resting pose)."""

    def start(self) -> str:
        """Start the rig (once) and return its device path."""
        from station.sim.rig import VirtualRig

        if self.rig is None:
            self.rig = VirtualRig(faults=self.faults, seed=self.seed, time_scale=self.time_scale)
            self.rig.start()
        return self.rig.path

    def stop(self) -> None:
        rig, self.rig = self.rig, None
        if rig is not None:
            rig.stop()

    def calibration(self, base):
        """The calibration the virtual sensors follow: the station's nominal defaults."""
        from station.acquire.calibration import Calibration

        return Calibration()

    def _now_s(self) -> float:
        return self.rig.clock.now_s() if self.rig is not None else 0.0

    def mount_mechanism(self, mechanism, label: str, cut: int, cycles: int) -> None:
        """``cycles`` is what the recording asks for; the hand goes on until it stops."""
        from station.sim.physics import make_source

        def mount() -> None:
            self._mount(make_source("mechanism", mechanism, seed=self.seed, cut=cut, cycles=None,
                                    t0_s=None, **self.pace))

        mount()
        self._let_go = mount

    def let_go(self) -> None:
        """The recording has stopped: the hand lets go, and the cut rests on the rig (mounted
        again, at rest until :meth:`start_hand`), so the next tare sees no press."""
        remount = self._let_go
        if remount is not None and self.rig is not None:
            remount()
            self._let_go = remount

    def mount_spring(self, variant, sample: int, cycles: int = 3) -> None:
        from station.sim.physics import make_source

        dims = (
            {"side_thickness_mm": variant.thickness_mm}
            if variant.kind == "side"
            else {"base_width_mm": variant.width_mm, "base_thickness_mm": variant.thickness_mm}
        )
        pace = dict(self.pace, speed_mm_s=min(self.pace["speed_mm_s"], 5.0))
        self._mount(make_source(variant.rig, None, seed=self.seed, cut=sample, cycles=cycles,
                                t0_s=None, **pace, **dims))

    def start_hand(self) -> None:
        """The recording has its first sample: the hand's lead-in starts now (rig time). Only
        the first call after a mount counts; a pose has no hand."""
        start = getattr(self._source, "start_cycles", None)
        if start is not None and self.rig is not None:
            start(self._now_s())

    def pose(self, *, force_n: float = 0.0, disp_mm: float = 0.0) -> None:
        """Hold the rig still: a known load on the force sensor, the slider at ``disp_mm``
        (what the technician does for each point of a two-point calibration)."""
        from station.sim import sensors
        from station.sim.rig import RestingBench

        supply_v = 5.0
        ratio = float(sensors.pot_ratio(sensors.POT_ZERO_MM + disp_mm, 0.0015))
        self._mount(RestingBench(sensors.force_to_volts(force_n), supply_v * ratio, supply_v))

    def _mount(self, source) -> None:
        self._let_go = None
        if self.rig is None:
            self.start()
        self._source = source
        self.rig.mount(source)
