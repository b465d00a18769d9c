# The rig's state, the ADC's set-up, and the frames the rig sends that are not samples
# (replies, errors). code.py streams; receive.py, commands.py and settings.py take the
# commands. Numbers are literals with comments rather than const() names: every distinct
# name stays in the board's heap as a qstr.

import board
import digitalio
import supervisor

import protocol
from ads1115 import ADS1115


class Rig:
    def __init__(self, port):
        self.port = port
        # CircuitPython's default (None) blocks a write for ever when the host stops reading
        # (a killed program): the firmware could then not even answer the next identify.
        port.write_timeout = 1.0  # s: nobody reading for this long, the frame is dropped
        self.buf = protocol.new_sample_buffer()
        self.rx = bytearray()  # received bytes, until a whole command frame is there
        self.ads = None
        self.adc_error = ""
        self.rate = 860
        self.gain = "2/3"
        self.channels = "012"
        self.supply_every = 16
        self.period_ms = 0
        self.contact = True  # the contact input is read
        self.streaming = False
        self.seq = 0
        self.sent = 0
        self.total = 0
        self.i2c_errors = 0
        self.sat_events = 0
        self.bad_frames = 0
        self.saturated = False
        self.a2 = 0
        self.stream_start = 0
        self.next_due = 0  # ticks_ms: of the next frame (period_ms) or ADC retry (no ADC)
        self.last_error_ms = {}
        self.pin = digitalio.DigitalInOut(board.D3)  # the contact switch, closing to GND
        self.pin.switch_to_input(pull=digitalio.Pull.UP)
        self.apply_settings()
        self.open_adc()

    def open_adc(self):
        self.next_due = (supervisor.ticks_ms() + 1000) & 0x1FFFFFFF  # retry in 1 s
        for _ in range(3):  # a glitch on the bus should not cost the ADC
            try:
                self.ads = ADS1115(board.I2C(), 0x48)
                self.adc_error = ""
                self.apply_settings()
                return
            except (OSError, ValueError, RuntimeError) as exc:
                self.adc_error = str(exc)
        self.ads = None
        self.error("no_adc", "ADS1115 not found at 0x48: " + self.adc_error, None)

    # Gain and rate to the chip, and the force sensor's saturation thresholds in counts
    # (its 0-5 V output at 4.95 V and 0.05 V: either end of its range).
    def apply_settings(self):
        n = protocol.GAIN_NAMES.index(self.gain)
        if self.ads is not None:
            self.ads.set(n, protocol.RATES_SPS.index(self.rate))
        n = 32768 / protocol.GAIN_FULL_SCALE_V[n]
        self.sat_high = min(int(4.95 * n), 32767)
        self.sat_low = int(0.05 * n)

    def send(self, kind, pairs):
        self.port.write(protocol.pack_text(kind, protocol.encode_fields(pairs)))

    # An error frame; unsolicited ones (command None) at most every 250 ms per code.
    def error(self, code, msg, command):
        now = supervisor.ticks_ms()
        n = self.last_error_ms.get(code)  # when the last one was sent
        if command is None and n is not None and protocol.ticks_diff(now, n) < 250:
            return
        self.last_error_ms[code] = now
        pairs = [("code", code), ("msg", msg)]
        if command is not None:
            pairs.append(("cmd", chr(command)))
        if code == "i2c":
            pairs.append(("count", self.i2c_errors))
        self.send(protocol.T_ERROR, pairs)

    def identity(self):
        return [("fw", protocol.FIRMWARE_NAME), ("ver", protocol.FIRMWARE_VERSION),
                ("proto", protocol.PROTOCOL_VERSION), ("board", board.board_id),
                ("adc", "ads1115" if self.ads is not None else "missing")]

    def config_pairs(self):
        return [("rate", self.rate), ("gain", self.gain), ("channels", self.channels),
                ("supply_every", self.supply_every), ("period_ms", self.period_ms),
                ("contact", 1 if self.contact else 0)]
