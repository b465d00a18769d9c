"""The installed firmware on micropython-m0 at the board's budget, driven by the host stack.

micropython-m0 is a 32-bit MicroPython with a fixed heap and stand-ins for the board's
modules (../shared/tools/README.md). It is found at ../shared/tools/micropython-m0 next to
the repository or at $STATION_MICROPYTHON; CI always has it, so there a missing interpreter
fails these tests instead of skipping them.
"""

from __future__ import annotations

import os

import pytest

from station.sim import micropython_m0

BUDGET_BYTES = 16_384  # about 8 % under the 17,808 B a Trinket M0 leaves code.py


def interpreter_or_skip():
    found = micropython_m0.find_interpreter()
    if found is None:
        reason = ("micropython-m0 not found (../shared/tools/micropython-m0 next to the repository, "
                  "or $STATION_MICROPYTHON)")
        if os.environ.get("CI") == "true":
            pytest.fail(reason + ": CI must have it")
        pytest.skip(reason)
    return found


@pytest.fixture(scope="module")
def interpreter():
    return interpreter_or_skip()


@pytest.fixture(scope="module")
def standins(interpreter):
    return micropython_m0.standin_bytes(interpreter)


def test_streams_thousands_of_frames_at_the_budget_allocating_nothing_per_frame(interpreter, standins):
    run = micropython_m0.stream_session(BUDGET_BYTES + standins, 3000, interpreter=interpreter,
                                        alloc_probe=True)
    assert run.ok, (run.error, run.console)
    assert run.samples >= 3000 and run.corrupt == 0 and run.gaps == 0
    assert run.sent == run.samples  # the stop reply counts every frame the host decoded
    assert run.status["streaming"] and run.status["adc"] == "ads1115" and run.status["i2c_errors"] == 0
    assert run.probe is not None, run.console
    assert run.probe.bytes_per_write == 0.0


def test_the_same_session_fails_with_a_heap_too_small(interpreter, standins):
    """The check can fail: with half the budget the firmware ends in MemoryError."""
    run = micropython_m0.stream_session(BUDGET_BYTES // 2 + standins, 100, interpreter=interpreter,
                                        timeout_s=10)
    assert not run.ok
    assert "MemoryError" in run.console


def test_a_missing_interpreter_skips_outside_ci_and_fails_in_ci(monkeypatch, tmp_path):
    monkeypatch.setenv("STATION_MICROPYTHON", str(tmp_path / "nowhere"))
    monkeypatch.setattr(micropython_m0, "REPO_DIR", tmp_path / "repo")
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI must have it"):
        interpreter_or_skip()
    monkeypatch.delenv("CI")
    with pytest.raises(pytest.skip.Exception, match="micropython-m0 not found"):
        interpreter_or_skip()
