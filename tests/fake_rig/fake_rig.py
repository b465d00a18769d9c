"""Test-side helpers for the virtual rig, for tests in any folder (see README.md here).

- ``ConstantBench`` / ``SineBench``: trivial bench sources (the physical world is the one
  thing tests may fake); the real physics is ``station.sim.physics.make_source``.
- ``running_rig(...)``: a :class:`station.sim.rig.VirtualRig` in this process (context manager).
- ``start_sim(tmp_path, ...)``: ``station sim`` in a subprocess on its own pty, with faults and a
  ledger; ``SimProcess.stop()`` ends it with SIGINT and returns the ledger dict.
- ``check_against_ledger(samples, ledger)``: every accepted sample is one the firmware sent,
  in the order sent and in its boot (the samples are a subsequence of the ledger's frames),
  and how many were lost on the wire.
- pytest fixtures ``rig_factory`` and ``sim_factory`` that clean up after themselves.
"""

from __future__ import annotations

import bisect
import contextlib
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Sequence

import pytest

from station.sim.rig import VirtualRig

REPO = Path(__file__).resolve().parents[2]


class ConstantBench:
    """Fixed pin voltages (A0..A3, volts) and contact state."""

    def __init__(self, volts: Sequence[float] = (2.5, 2.5, 5.0, 0.0), contact: bool = False) -> None:
        self.volts = tuple(float(v) for v in volts)
        self.closed = contact

    def pin_voltages(self, t_s: float) -> tuple[float, float, float, float]:
        return self.volts  # type: ignore[return-value]

    def contact(self, t_s: float) -> bool:
        return self.closed


class SineBench:
    """A0 swings 2.5 +/- ``amplitude_v`` at ``freq_hz``; the wiper follows; contact closes on
    the low half of the swing (force up)."""

    def __init__(self, amplitude_v: float = 1.5, freq_hz: float = 1.0, supply_v: float = 5.0) -> None:
        self.amplitude_v = amplitude_v
        self.freq_hz = freq_hz
        self.supply_v = supply_v

    def pin_voltages(self, t_s: float) -> tuple[float, float, float, float]:
        s = math.sin(2 * math.pi * self.freq_hz * t_s)
        return (2.5 - self.amplitude_v * s, self.supply_v * (0.5 + 0.4 * s), self.supply_v, 0.0)

    def contact(self, t_s: float) -> bool:
        return math.sin(2 * math.pi * self.freq_hz * t_s) > 0.5


@contextlib.contextmanager
def running_rig(source: Any = None, **kwargs: Any) -> Iterator[VirtualRig]:
    """A started VirtualRig (``faults=``, ``seed=``, ``time_scale=`` as for VirtualRig)."""
    rig = VirtualRig(source if source is not None else ConstantBench(), **kwargs)
    rig.start()
    try:
        yield rig
    finally:
        rig.stop()


@dataclass
class SimProcess:
    """A ``station sim`` subprocess; ``path`` is the device path it printed first."""

    proc: subprocess.Popen
    path: str
    ledger_path: Path | None

    def stop(self, timeout_s: float = 10.0) -> dict[str, Any] | None:
        """SIGINT, wait, and return the ledger (None without ``--ledger``)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise AssertionError("station sim did not stop on SIGINT")
        if self.proc.stdout:
            self.proc.stdout.close()
        if self.ledger_path is None:
            return None
        return json.loads(self.ledger_path.read_text())


def station_command(*args: str) -> list[str]:
    """The argv that runs the station CLI with this interpreter."""
    return [sys.executable, "-m", "station", *args]


def start_sim(
    tmp_path: Path,
    *args: str,
    faults: str = "",
    seed: int = 0,
    rig: str = "side-spring",
    ledger: bool = True,
    timeout_s: float = 30.0,
) -> SimProcess:
    """Start ``station sim`` (side-spring rig unless told) and wait for its device path."""
    ledger_path = tmp_path / f"ledger-{seed}-{time.monotonic_ns()}.json" if ledger else None
    argv = station_command("sim", "--rig", rig, "--seed", str(seed), *args)
    if faults:
        argv += ["--faults", faults]
    if ledger_path is not None:
        argv += ["--ledger", str(ledger_path)]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=REPO, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    deadline = time.monotonic() + timeout_s
    line = ""
    while time.monotonic() < deadline:
        line = proc.stdout.readline().strip()  # type: ignore[union-attr]
        if line or proc.poll() is not None:
            break
    if not line:
        proc.kill()
        err = proc.stderr.read() if proc.stderr else ""  # type: ignore[union-attr]
        raise AssertionError(f"station sim printed no device path: {err}")
    for _ in range(100):
        if os.path.exists(line):
            break
        time.sleep(0.05)
    return SimProcess(proc, line, ledger_path)


@dataclass(frozen=True)
class LedgerCheck:
    accepted: int
    sent: int
    lost_on_wire: int
    unmatched: tuple[tuple[int, ...], ...]
    #: accepted samples that match only frames the ledger says did not reach the host
    #: (dropped, corrupt, unread, overflow): must be empty too
    not_delivered: tuple[tuple[int, ...], ...] = ()


def _key(seq: int, a0: int, a1: int, a2: int, contact: int) -> tuple[int, int, int, int, int]:
    return (int(seq), int(a0), int(a1), int(a2), int(contact))


def check_against_ledger(samples: Any, ledger: dict[str, Any]) -> LedgerCheck:
    """Compare accepted samples (structured array or CSV rows, in the order accepted) with
    the ledger's frames (in the order sent, boot after boot).

    Each sample must be the next matching frame the firmware sent after the previous sample's
    (the samples are a subsequence of the frames): boot-aware, since after a reset the
    sequence numbers start again and a boot-2 sample must not pass as the boot-1 frame with
    the same numbers. ``unmatched`` lists accepted samples with no such frame,
    ``not_delivered`` those whose frame was lost on the wire (both must be empty).
    """
    frames = ledger["frames"]
    where: dict[tuple[int, ...], list[int]] = {}
    for i, f in enumerate(frames):
        where.setdefault(_key(f["seq"], f["a0"], f["a1"], f["a2"], f["contact"]), []).append(i)
    if isinstance(samples, list):
        keys = [_key(r["seq"], r["a0"], r["a1"], r["a2"], r["contact"]) for r in samples]
    else:
        keys = [_key(*row) for row in zip(samples["seq"], samples["a0"], samples["a1"],
                                          samples["a2"], samples["contact"])]
    unmatched, not_delivered = [], []
    after = -1  # index of the frame the previous sample matched
    for k in keys:
        candidates = where.get(k, [])
        j = bisect.bisect_right(candidates, after)
        if j == len(candidates):
            unmatched.append(k)
            continue
        after = candidates[j]
        if frames[after]["fate"] != "delivered":
            not_delivered.append(k)
    lost = sum(1 for f in frames if f["fate"] != "delivered")
    return LedgerCheck(len(keys), len(frames), lost, tuple(unmatched), tuple(not_delivered))


def read_dump(path: Path) -> list[dict[str, int]]:
    """The rows of a ``station probe --dump`` CSV, as ints."""
    with Path(path).open() as fh:
        return [{k: int(v) for k, v in row.items()} for row in csv.DictReader(fh)]


@pytest.fixture
def rig_factory():
    """``rig_factory(source=None, **VirtualRig kwargs) -> started VirtualRig``; stopped after."""
    rigs: list[VirtualRig] = []

    def make(source: Any = None, **kwargs: Any) -> VirtualRig:
        rig = VirtualRig(source if source is not None else ConstantBench(), **kwargs)
        rig.start()
        rigs.append(rig)
        return rig

    yield make
    for rig in rigs:
        rig.stop()


@pytest.fixture
def sim_factory(tmp_path):
    """``sim_factory(*args, faults=..., seed=..., rig=...) -> SimProcess``; stopped after."""
    procs: list[SimProcess] = []

    def make(*args: str, **kwargs: Any) -> SimProcess:
        sim = start_sim(tmp_path, *args, **kwargs)
        procs.append(sim)
        return sim

    yield make
    for sim in procs:
        try:
            sim.stop()
        except AssertionError:
            pass
