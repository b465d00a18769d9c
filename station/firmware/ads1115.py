# The ADS1115 at register level (TI SBAS444, section 8.6 "Register Map"), on busio.I2C.
#
# No driver library: on the Trinket M0, adafruit_ads1x15 alone keeps ~10 KB of the ~17.8 KB
# heap. Every read is a single-shot conversion: write the config register (pointer 1) with
# OS = 1 (start), MUX = 1xx (AINx against GND), the PGA and DR fields, MODE = 1 (single
# shot) and COMP_QUE = 11 (comparator off); read config until OS = 1 (done); then read the
# conversion register (pointer 0), two's complement. The buffers are allocated once: a read
# allocates nothing. Numbers are literals, not const() names: every name stays in the
# board's heap as a qstr.

import supervisor


class ADS1115:
    def __init__(self, i2c, address):
        self.i2c = i2c
        self.address = address
        self.bits = 0  # the PGA and DR fields of the config register
        self.buf = bytearray(3)  # pointer byte, then a 16-bit register value
        self.value = bytearray(2)
        # CircuitPython's busio.I2C needs the lock for every transaction; the firmware is
        # the bus's only user, so it takes it once and keeps it (False: it already has it,
        # from an earlier try on the same board.I2C()).
        i2c.try_lock()
        self.register(1)  # OSError (ENODEV) when no chip answers

    # gain: the PGA field 0..5 (6.144 .. 0.256 V full scale); rate: the DR field 0..7
    # (8 .. 860 SPS)
    def set(self, gain, rate):
        self.bits = (gain << 9) | (rate << 5)

    # the 16-bit value of register n (0 conversion, 1 config)
    def register(self, n):
        self.buf[0] = n
        self.i2c.writeto_then_readfrom(self.address, self.buf, self.value, out_end=1)
        return (self.value[0] << 8) | self.value[1]

    # one single-shot conversion of AINn against GND, in signed counts
    def read(self, n):
        n = 0x8000 | ((4 + n) << 12) | self.bits | 0x0100 | 0x0003
        buf = self.buf
        buf[0] = 1
        buf[1] = n >> 8
        buf[2] = n & 0xFF
        self.i2c.writeto(self.address, buf)
        n = supervisor.ticks_ms()
        while not self.register(1) & 0x8000:
            # 250 ms > the slowest conversion (8 SPS: 125 ms, +10 % oscillator); ticks wrap
            # at 2**29
            if (supervisor.ticks_ms() - n) & 0x1FFFFFFF > 250:
                raise OSError(116)  # ETIMEDOUT: the chip never finished the conversion
        n = self.register(0)
        return n - 0x10000 if n & 0x8000 else n
