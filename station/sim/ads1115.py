"""A register-level ADS1115 (TI SBAS444) on an emulated I2C bus.

The chip is what the real ``adafruit_ads1x15`` driver talks to in the virtual rig: a pointer
register, the config register (OS, MUX, PGA, MODE, DR, comparator bits), the conversion
register (two's complement, saturating at the full-scale codes) and the two threshold
registers. Conversions take 1/DR seconds of the rig's clock; the input voltage is sampled
from ``source.pin_voltages(t_s)`` (A0..A3, volts) at the end of each conversion and clamped
to the ESD diodes' range (GND - 0.3 V .. VDD + 0.3 V) as a real input would be.

Timing and the host's two cores: the driver polls the OS bit in a tight loop. When the
chip runs on a wall clock (``wait_for_conversion=True``), a config read that arrives during
a conversion sleeps until the conversion ends instead of answering "busy" thousands of
times; on a manual clock (tests) it answers busy exactly as the silicon does.
"""

from __future__ import annotations

import threading
from typing import Callable, Protocol

RESET_CONFIG = 0x8583
RESET_LO_THRESH = 0x8000
RESET_HI_THRESH = 0x7FFF

REG_CONVERSION = 0x00
REG_CONFIG = 0x01
REG_LO_THRESH = 0x02
REG_HI_THRESH = 0x03

#: PGA field -> full-scale range in volts (codes 5..7 all mean 0.256 V)
PGA_FULL_SCALE_V = (6.144, 4.096, 2.048, 1.024, 0.512, 0.256, 0.256, 0.256)
#: DR field -> data rate in samples per second
DATA_RATES_SPS = (8, 16, 32, 64, 128, 250, 475, 860)
#: MUX field -> (positive input, negative input or None for GND)
MUX_INPUTS = ((0, 1), (0, 3), (1, 3), (2, 3), (0, None), (1, None), (2, None), (3, None))


class VoltageSource(Protocol):
    def pin_voltages(self, t_s: float) -> tuple[float, float, float, float]: ...


class Clock(Protocol):
    def now_s(self) -> float: ...

    def sleep(self, seconds: float) -> None: ...


def volts_to_code(volts: float, full_scale_v: float) -> int:
    """The conversion code for a differential input voltage (saturates at the rails)."""
    code = int(round(volts / full_scale_v * 32768.0))
    return max(-32768, min(32767, code))


class ADS1115:
    """The chip's registers and conversion engine. Thread-safe."""

    def __init__(
        self,
        source: VoltageSource,
        clock: Clock,
        *,
        vdd_v: float = 5.0,
        wait_for_conversion: bool = True,
        override: Callable[[float, tuple[float, ...]], tuple[float, ...]] | None = None,
        rate_error: float = 0.0,
    ) -> None:
        self._source = source
        self._clock = clock
        self.vdd_v = vdd_v
        self.wait_for_conversion = wait_for_conversion
        #: optional hook (t_s, volts) -> volts, used by the fault layer to force saturation
        self.override = override
        #: the internal oscillator's error: this chip converts at DR x (1 + rate_error)
        #: (the datasheet allows +/-10 %)
        self.rate_error = rate_error
        self._lock = threading.RLock()
        self.conversions = 0
        self.power_on_reset()

    # -- state -----------------------------------------------------------------------------
    def power_on_reset(self) -> None:
        with self._lock:
            self.pointer = REG_CONVERSION
            self.config = RESET_CONFIG
            self.lo_thresh = RESET_LO_THRESH
            self.hi_thresh = RESET_HI_THRESH
            self.conversion = 0
            self._busy_until_s: float | None = None
            self._continuous_start_s: float | None = None
            self._last_sample_index = -1

    def set_source(self, source: VoltageSource) -> None:
        with self._lock:
            self._source = source

    @property
    def source(self) -> VoltageSource:
        return self._source

    @property
    def data_rate_sps(self) -> int:
        return DATA_RATES_SPS[(self.config >> 5) & 0x7]

    @property
    def conversion_time_s(self) -> float:
        """Seconds per conversion at the configured data rate, with this chip's oscillator."""
        return 1.0 / (self.data_rate_sps * (1.0 + self.rate_error))

    @property
    def full_scale_v(self) -> float:
        return PGA_FULL_SCALE_V[(self.config >> 9) & 0x7]

    @property
    def single_shot(self) -> bool:
        return bool(self.config & 0x0100)

    # -- I2C side --------------------------------------------------------------------------
    def i2c_write(self, data: bytes) -> None:
        """A write transaction: pointer byte, optionally followed by a 16-bit value."""
        if not data:
            return  # address probe
        with self._lock:
            self._settle()
            self.pointer = data[0] & 0x03
            if len(data) >= 3:
                self._write_register(self.pointer, (data[1] << 8) | data[2])

    def i2c_read(self, count: int) -> bytes:
        """A read transaction of ``count`` bytes from the register the pointer selects."""
        if self.wait_for_conversion and self.pointer == REG_CONFIG:
            self._wait_out_conversion()
        with self._lock:
            self._settle()
            value = self._read_register(self.pointer)
        out = bytes(((value >> 8) & 0xFF, value & 0xFF))
        return (out * ((count + 1) // 2))[:count]

    # -- internals -------------------------------------------------------------------------
    def _write_register(self, reg: int, value: int) -> None:
        if reg == REG_CONFIG:
            start = bool(value & 0x8000)
            was_continuous = not self.single_shot
            self.config = (self.config & 0x8000) | (value & 0x7FFF)
            if self.single_shot:
                self._continuous_start_s = None
                if was_continuous and self._busy_until_s is None:
                    self.config |= 0x8000  # power-down after the running conversion
                if start and self._busy_until_s is None:
                    self._busy_until_s = self._clock.now_s() + self.conversion_time_s
                    self.config &= 0x7FFF
            else:
                self._busy_until_s = None
                self._continuous_start_s = self._clock.now_s()
                self._last_sample_index = -1
                self.config &= 0x7FFF  # OS reads 0 while converting continuously
        elif reg == REG_LO_THRESH:
            self.lo_thresh = value
        elif reg == REG_HI_THRESH:
            self.hi_thresh = value
        # the conversion register is read-only

    def _read_register(self, reg: int) -> int:
        if reg == REG_CONVERSION:
            return self.conversion & 0xFFFF
        if reg == REG_CONFIG:
            return self.config
        if reg == REG_LO_THRESH:
            return self.lo_thresh
        return self.hi_thresh

    def _wait_out_conversion(self) -> None:
        with self._lock:
            until = self._busy_until_s
        if until is not None:
            remaining = until - self._clock.now_s()
            if remaining > 0:
                self._clock.sleep(remaining)

    def _settle(self) -> None:
        """Bring the registers up to the present time of the clock."""
        now = self._clock.now_s()
        if self._busy_until_s is not None and now >= self._busy_until_s:
            self.conversion = self._convert(self._busy_until_s)
            self._busy_until_s = None
            self.config |= 0x8000
        elif self._continuous_start_s is not None:
            period = self.conversion_time_s
            index = int((now - self._continuous_start_s) / period)
            if index >= 1 and index != self._last_sample_index:
                self._last_sample_index = index
                self.conversion = self._convert(self._continuous_start_s + index * period)

    def _convert(self, t_s: float) -> int:
        volts = tuple(self._source.pin_voltages(t_s))
        if self.override is not None:
            volts = tuple(self.override(t_s, volts))
        lo, hi = -0.3, self.vdd_v + 0.3
        volts = tuple(min(hi, max(lo, v)) for v in volts)
        pos, neg = MUX_INPUTS[(self.config >> 12) & 0x7]
        diff = volts[pos] - (0.0 if neg is None else volts[neg])
        self.conversions += 1
        return volts_to_code(diff, self.full_scale_v)


class I2CBus:
    """The devices on the rig's I2C bus, by 7-bit address, with an optional fault hook.

    ``fault(address)`` may raise ``OSError`` to make one transaction fail (a glitch on the
    wire); a missing address raises ``OSError(19)`` like CircuitPython's busio (ENODEV).
    """

    def __init__(self) -> None:
        self.devices: dict[int, ADS1115] = {}
        self.fault: Callable[[int], None] | None = None
        self.transactions = 0

    def _device(self, address: int) -> ADS1115:
        self.transactions += 1
        if self.fault is not None:
            self.fault(address)
        device = self.devices.get(address)
        if device is None:
            raise OSError(19, "No such device")
        return device

    def write(self, address: int, data: bytes) -> None:
        self._device(address).i2c_write(data)

    def read(self, address: int, count: int) -> bytes:
        return self._device(address).i2c_read(count)

    def scan(self) -> list[int]:
        return sorted(self.devices)
