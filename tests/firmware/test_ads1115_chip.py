"""The emulated ADS1115 at register level, and the real Adafruit driver talking to it."""

from __future__ import annotations

import types

import pytest
from adafruit_ads1x15 import ADS1115 as DriverADS1115
from adafruit_ads1x15 import AnalogIn, ads1x15

from station.sim import hostmods
from station.sim.ads1115 import ADS1115, DATA_RATES_SPS, I2CBus, RESET_CONFIG, volts_to_code

from fake_rig import ConstantBench


class ManualClock:
    """Time that moves only when something sleeps (or the test says so)."""

    def __init__(self) -> None:
        self.t = 0.0

    def now_s(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.t += max(0.0, seconds)


def read_reg(chip: ADS1115, reg: int) -> int:
    chip.i2c_write(bytes([reg]))
    hi, lo = chip.i2c_read(2)
    return hi << 8 | lo


def write_reg(chip: ADS1115, reg: int, value: int) -> None:
    chip.i2c_write(bytes([reg, value >> 8, value & 0xFF]))


def test_power_on_register_values():
    chip = ADS1115(ConstantBench(), ManualClock(), wait_for_conversion=False)
    assert RESET_CONFIG == 0x8583
    assert read_reg(chip, 0x01) == 0x8583
    assert read_reg(chip, 0x02) == 0x8000
    assert read_reg(chip, 0x03) == 0x7FFF
    assert read_reg(chip, 0x00) == 0  # no conversion yet


def test_pointer_is_kept_between_reads():
    chip = ADS1115(ConstantBench(), ManualClock(), wait_for_conversion=False)
    chip.i2c_write(b"\x03")
    assert chip.i2c_read(2) == b"\x7f\xff"
    assert chip.i2c_read(2) == b"\x7f\xff"


def test_single_shot_os_bit_and_conversion_time():
    clock = ManualClock()
    chip = ADS1115(ConstantBench((3.0, 0, 0, 0)), clock, wait_for_conversion=False)
    # OS=1 start, MUX=100 (AIN0/GND), PGA=000 (6.144 V), single-shot, DR=111 (860 SPS)
    write_reg(chip, 0x01, 0x8000 | 0x4000 | 0x0100 | 0x00E0 | 0x0003)
    assert read_reg(chip, 0x01) & 0x8000 == 0  # converting
    clock.t += 0.5 / 860
    assert read_reg(chip, 0x01) & 0x8000 == 0
    clock.t += 0.6 / 860
    assert read_reg(chip, 0x01) & 0x8000  # done
    assert read_reg(chip, 0x00) == volts_to_code(3.0, 6.144) == round(3.0 / 6.144 * 32768)


@pytest.mark.parametrize("dr_field,rate", list(enumerate(DATA_RATES_SPS)))
def test_each_data_rate_takes_one_over_dr(dr_field, rate):
    clock = ManualClock()
    chip = ADS1115(ConstantBench((1.0, 0, 0, 0)), clock, wait_for_conversion=False)
    write_reg(chip, 0x01, 0x8000 | 0x4000 | 0x0100 | (dr_field << 5) | 0x0003)
    clock.t = 0.99 / rate
    assert read_reg(chip, 0x01) & 0x8000 == 0
    clock.t = 1.01 / rate
    assert read_reg(chip, 0x01) & 0x8000


def test_differential_negative_is_twos_complement():
    clock = ManualClock()
    chip = ADS1115(ConstantBench((1.0, 2.0, 0, 0)), clock, wait_for_conversion=False)
    # MUX=000 (AIN0-AIN1), PGA=001 (4.096 V)
    write_reg(chip, 0x01, 0x8000 | 0x0000 | 0x0200 | 0x0100 | 0x0080 | 0x0003)
    clock.t = 1.0
    raw = read_reg(chip, 0x00)
    assert raw & 0x8000
    assert raw - 0x10000 == round(-1.0 / 4.096 * 32768)


@pytest.mark.parametrize(
    "pga,volts,code",
    [
        (0b000, 7.0, round(5.3 / 6.144 * 32768)),  # clamped by the input diodes at VDD + 0.3 V
        (0b001, 4.5, 32767),                        # beyond full scale: saturates
        (0b101, 0.3, 32767),
        (0b000, -1.0, round(-0.3 / 6.144 * 32768)),
    ],
)
def test_saturation_at_the_rails(pga, volts, code):
    clock = ManualClock()
    chip = ADS1115(ConstantBench((volts, 0, 0, 0)), clock, wait_for_conversion=False)
    write_reg(chip, 0x01, 0x8000 | 0x4000 | (pga << 9) | 0x0100 | 0x00E0 | 0x0003)
    clock.t = 1.0
    raw = read_reg(chip, 0x00)
    assert (raw - 0x10000 if raw & 0x8000 else raw) == code


def _driver(source, *, with_chip=True, pullups=True):
    clock = ManualClock()
    bus = I2CBus()
    chip = ADS1115(source, clock, wait_for_conversion=True)
    if with_chip:
        bus.devices[0x48] = chip
    board = types.SimpleNamespace(bus=bus, i2c_pullups=pullups)
    modules = hostmods.load_modules(board)
    return modules["busio"].I2C(None, None), chip, clock


def test_real_driver_reads_each_channel_at_gain_two_thirds():
    i2c, chip, clock = _driver(ConstantBench((2.5, 1.25, 5.0, 0.1)))
    ads = DriverADS1115(i2c, gain=2 / 3, data_rate=860)
    values = [AnalogIn(ads, pin).value for pin in (ads1x15.Pin.A0, ads1x15.Pin.A1, ads1x15.Pin.A2, ads1x15.Pin.A3)]
    assert values == [volts_to_code(v, 6.144) for v in (2.5, 1.25, 5.0, 0.1)]
    assert AnalogIn(ads, ads1x15.Pin.A0).voltage == pytest.approx(2.5, abs=0.0002)
    assert clock.t == pytest.approx(5 / 860 + 0, rel=0.01)  # one conversion time per read (voltage reads too)


@pytest.mark.parametrize("gain,full_scale", [(1, 4.096), (2, 2.048), (4, 1.024), (8, 0.512), (16, 0.256)])
def test_real_driver_gains(gain, full_scale):
    i2c, chip, _ = _driver(ConstantBench((0.2, 0, 0, 0)))
    ads = DriverADS1115(i2c, gain=gain)
    assert chip.full_scale_v == full_scale
    expected = 32767 if 0.2 >= full_scale else volts_to_code(0.2, full_scale)
    assert AnalogIn(ads, ads1x15.Pin.A0).value == expected


@pytest.mark.parametrize("rate", DATA_RATES_SPS)
def test_real_driver_data_rates(rate):
    i2c, chip, clock = _driver(ConstantBench((1.0, 0, 0, 0)))
    ads = DriverADS1115(i2c, gain=1, data_rate=rate)
    start = clock.t
    AnalogIn(ads, ads1x15.Pin.A0).value
    assert chip.data_rate_sps == rate
    assert clock.t - start == pytest.approx(1 / rate)


def test_real_driver_differential_and_saturation():
    i2c, _, _ = _driver(ConstantBench((0.5, 4.9, 0, 0)))
    ads = DriverADS1115(i2c, gain=1)
    assert AnalogIn(ads, ads1x15.Pin.A0, ads1x15.Pin.A1).value == -32768


def test_real_driver_continuous_mode():
    i2c, chip, clock = _driver(ConstantBench((1.0, 0, 0, 0)))
    ads = DriverADS1115(i2c, gain=1, data_rate=860, mode=ads1x15.Mode.CONTINUOUS)
    channel = AnalogIn(ads, ads1x15.Pin.A0)
    clock.t += 0.01
    assert channel.value == volts_to_code(1.0, 4.096)
    assert not chip.single_shot


def test_real_driver_reports_a_missing_device():
    i2c, _, _ = _driver(ConstantBench(), with_chip=False)
    with pytest.raises(ValueError, match="No I2C device at address: 0x48"):
        DriverADS1115(i2c)


def test_i2c_without_pullups_fails_like_circuitpython():
    with pytest.raises(RuntimeError, match="No pull up found"):
        _driver(ConstantBench(), pullups=False)


def test_the_oscillator_error_scales_the_conversion_time():
    clock = ManualClock()
    chip = ADS1115(ConstantBench((1.0, 0, 0, 0)), clock, wait_for_conversion=False, rate_error=0.1)
    write_reg(chip, 0x01, 0x8000 | 0x4000 | 0x0100 | (4 << 5) | 0x0003)  # 128 SPS
    clock.t = 0.99 / (128 * 1.1)
    assert read_reg(chip, 0x01) & 0x8000 == 0
    clock.t = 1.01 / (128 * 1.1)
    assert read_reg(chip, 0x01) & 0x8000


# -- the firmware's own register code (station/firmware/ads1115.py) on the same chip --------

def _firmware_adc(source, *, with_chip=True):
    """The firmware's ADS1115 class on the emulated bus, as the board's code.py imports it."""
    clock = ManualClock()
    bus = I2CBus()
    chip = ADS1115(source, clock, wait_for_conversion=True)
    if with_chip:
        bus.devices[0x48] = chip
    board = types.SimpleNamespace(bus=bus, i2c_pullups=True,
                                  ms_since_boot=lambda: int(clock.t * 1000))
    modules = hostmods.load_modules(board)
    firmware_ads = hostmods.import_firmware("ads1115", modules).ADS1115
    return firmware_ads, modules["busio"].I2C(None, None), chip, clock


@pytest.mark.parametrize("pga,full_scale", list(enumerate((6.144, 4.096, 2.048, 1.024, 0.512, 0.256))))
def test_firmware_reads_each_channel_at_each_gain(pga, full_scale):
    volts = (2.5, 1.25, 5.0, 0.1)
    firmware_ads, i2c, chip, clock = _firmware_adc(ConstantBench(volts))
    adc = firmware_ads(i2c, 0x48)
    adc.set(pga, 7)
    for channel in range(3):
        assert adc.read(channel) == volts_to_code(volts[channel], full_scale)
        assert chip.single_shot and chip.full_scale_v == full_scale
        assert (chip.config >> 12) & 7 == 4 + channel  # MUX: AINx against GND
        assert chip.config & 0x3 == 0x3  # comparator off


@pytest.mark.parametrize("dr_field,rate", list(enumerate(DATA_RATES_SPS)))
def test_firmware_waits_one_conversion_time_per_read(dr_field, rate):
    firmware_ads, i2c, chip, clock = _firmware_adc(ConstantBench((1.0, 0, 0, 0)))
    adc = firmware_ads(i2c, 0x48)
    adc.set(1, dr_field)
    start = clock.t
    assert adc.read(0) == volts_to_code(1.0, 4.096)
    assert chip.data_rate_sps == rate
    assert clock.t - start == pytest.approx(1 / rate)  # it polled OS until the conversion ended


def test_firmware_and_official_driver_read_the_same_codes():
    volts = (3.3, 0.7, 4.8, 0.0)
    firmware_ads, i2c, _, _ = _firmware_adc(ConstantBench(volts))
    ours = firmware_ads(i2c, 0x48)
    driver_i2c, _, _ = _driver(ConstantBench(volts))
    for gain, pga in ((2 / 3, 0), (1, 1), (2, 2)):
        theirs = DriverADS1115(driver_i2c, gain=gain, data_rate=860)
        ours.set(pga, 7)
        for pin in (ads1x15.Pin.A0, ads1x15.Pin.A1, ads1x15.Pin.A2):
            assert ours.read(pin) == AnalogIn(theirs, pin).value


def test_firmware_below_ground_is_negative_and_a_missing_chip_is_an_oserror():
    firmware_ads, i2c, _, _ = _firmware_adc(ConstantBench((-1.0, 0, 0, 0)))
    adc = firmware_ads(i2c, 0x48)
    assert adc.read(0) == round(-0.3 / 6.144 * 32768) < 0  # clamped by the input diode
    firmware_ads, i2c, _, _ = _firmware_adc(ConstantBench(), with_chip=False)
    with pytest.raises(OSError):
        firmware_ads(i2c, 0x48)
