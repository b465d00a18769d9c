# Shape-Haptics Station rig firmware for the Adafruit Trinket M0 (CircuitPython 9/10).
#
# Reads an ADS1115 (0x48 on board.SDA/board.SCL) through the official adafruit_ads1x15
# driver: A0 = force sensor 0-5 V output, A1 = slide-pot wiper, A2 = slide-pot supply.
# An optional contact switch closes board.D3 to GND. Speaks the station wire protocol
# (protocol.py, docs/protocol.md) on the usb_cdc data channel that boot.py enables; the
# console stays free for the REPL and tracebacks.
#
# CircuitPython constraints kept here: no f-strings, no long integers (every int < 2**30),
# and the streaming loop allocates nothing of its own per sample (the sample frame buffer
# is allocated once; the driver allocates a 1-byte pointer buffer per register read).

import board
import digitalio
import gc
import supervisor
import time
import usb_cdc
from micropython import const

import protocol as wire
from adafruit_ads1x15 import ADS1115, AnalogIn, ads1x15

ADC_ADDRESS = const(0x48)
TICKS_MASK = const(0x1FFFFFFF)  # supervisor.ticks_ms() wraps at 2**29
SEQ_MASK = const(0x1FFFFFFF)
ERROR_HOLDOFF_MS = const(250)  # at most 4 error frames per second per kind
ADC_RETRY_MS = const(1000)
RX_LIMIT = const(512)
SENSOR_HIGH_V = 4.95  # the force sensor's 0-5 V output at either end of its range
SENSOR_LOW_V = 0.05
CONTACT_PIN = board.D3

_GAINS = {"2/3": 2 / 3, "1": 1, "2": 2, "4": 4, "8": 8, "16": 16}


def ticks_diff(a, b):
    """a - b in ms for two supervisor.ticks_ms() values, across the 2**29 wrap."""
    d = (a - b) & TICKS_MASK
    if d & 0x10000000:
        d -= 0x20000000
    return d


WRITE_TIMEOUT_S = 1.0  # nobody reading for this long: drop the frame rather than hang


class Rig:
    def __init__(self, port):
        self.port = port
        # CircuitPython's default (None) blocks a write for ever when the host stops reading
        # (a killed program): the firmware could then not even answer the next identify.
        port.write_timeout = WRITE_TIMEOUT_S
        self.buf = wire.new_sample_buffer()
        self.rx = bytearray()
        self.ads = None
        self.inputs = None
        self.adc_error = ""
        self.gain = "2/3"
        self.rate = 860
        self.channels = "012"
        self.supply_every = 16
        self.period_ms = 0
        self.contact_enabled = True
        self.contact = None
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
        self.next_due = 0
        self.last_error_ms = {}
        self.last_adc_try = 0
        self.boot_ms = supervisor.ticks_ms()
        self.sat_high = 32767
        self.sat_low = -32768
        self.open_contact()
        self.open_adc()

    # -- hardware -----------------------------------------------------------------------
    def open_adc(self):
        self.last_adc_try = supervisor.ticks_ms()
        problem = ""
        for _ in range(3):  # a glitch on the bus should not cost the ADC
            try:
                i2c = board.I2C()
                self.ads = ADS1115(i2c, gain=_GAINS[self.gain], data_rate=self.rate,
                                   address=ADC_ADDRESS)
                self.inputs = (AnalogIn(self.ads, ads1x15.Pin.A0),
                               AnalogIn(self.ads, ads1x15.Pin.A1),
                               AnalogIn(self.ads, ads1x15.Pin.A2))
                self.adc_error = ""
                self.update_thresholds()
                return
            except (OSError, ValueError, RuntimeError) as exc:
                problem = str(exc)
        self.ads = None
        self.inputs = None
        self.adc_error = problem
        self.error("no_adc", "ADS1115 not found at 0x48: " + problem, None)

    def open_contact(self):
        if self.contact is None:
            self.contact = digitalio.DigitalInOut(CONTACT_PIN)
            self.contact.switch_to_input(pull=digitalio.Pull.UP)

    def update_thresholds(self):
        full_scale = wire.GAIN_FULL_SCALE_V[wire.GAIN_NAMES.index(self.gain)]
        code = int(SENSOR_HIGH_V / full_scale * 32768)
        self.sat_high = code if code < 32767 else 32767
        self.sat_low = int(SENSOR_LOW_V / full_scale * 32768)

    # -- frames out ---------------------------------------------------------------------
    def send_text(self, frame_type, text):
        self.port.write(wire.pack_text(frame_type, text))

    def reply(self, command, pairs):
        self.send_text(command + wire.REPLY_OFFSET, wire.encode_fields(pairs))

    def error(self, code, message, command):
        now = supervisor.ticks_ms()
        last = self.last_error_ms.get(code)
        if command is None and last is not None and ticks_diff(now, last) < ERROR_HOLDOFF_MS:
            return
        self.last_error_ms[code] = now
        pairs = [("code", code), ("msg", message)]
        if command is not None:
            pairs.append(("cmd", chr(command)))
        if code == "i2c":
            pairs.append(("count", self.i2c_errors))
        self.send_text(wire.T_ERROR, wire.encode_fields(pairs))

    def boot_notice(self):
        pairs = [("fw", wire.FIRMWARE_NAME), ("ver", wire.FIRMWARE_VERSION),
                 ("proto", wire.PROTOCOL_VERSION), ("board", board.board_id),
                 ("adc", "ads1115" if self.ads is not None else "missing")]
        self.send_text(wire.T_BOOT, wire.encode_fields(pairs))

    def config_pairs(self):
        return [("rate", self.rate), ("gain", self.gain), ("channels", self.channels),
                ("supply_every", self.supply_every), ("period_ms", self.period_ms),
                ("contact", 1 if self.contact_enabled else 0)]

    # -- commands -----------------------------------------------------------------------
    def poll(self, wait_s):
        port = self.port
        chunk = None
        if wait_s > 0:
            port.timeout = wait_s
            chunk = port.read(1)
        waiting = port.in_waiting
        if not chunk and not waiting:
            return
        if chunk:
            self.rx.extend(chunk)
        if waiting:
            self.rx.extend(port.read(waiting))
        self.parse()

    def parse(self):
        rx = self.rx
        pos = 0
        end = len(rx)
        while pos < end:
            status, at, length = wire.scan(rx, pos, end)
            if status == 1:
                command = rx[at + 2]
                try:
                    text = str(bytes(rx[at + 4:at + length - 2]), "ascii")
                except ValueError:  # UnicodeError: a host bug, not a reason to stop
                    self.error("bad_frame", "command payload is not ASCII", command)
                else:
                    self.handle(command, text)
                pos = at + length
            elif status == -1:
                self.bad_frames += 1
                pos = at + 1
            elif status == 0:
                pos = at
                break
            else:
                pos = at
                break
        rx = rx[pos:]
        if len(rx) > RX_LIMIT:
            rx = rx[len(rx) - RX_LIMIT:]
        self.rx = rx

    def handle(self, command, text):
        if command == wire.T_IDENTIFY:
            pairs = [("fw", wire.FIRMWARE_NAME), ("ver", wire.FIRMWARE_VERSION),
                     ("proto", wire.PROTOCOL_VERSION), ("board", board.board_id),
                     ("adc", "ads1115" if self.ads is not None else "missing"),
                     ("addr", "0x48"), ("seq_mod", SEQ_MASK + 1),
                     ("ticks_mod", TICKS_MASK + 1)]
            self.reply(command, pairs + self.config_pairs())
        elif command == wire.T_CONFIGURE:
            problem = self.configure(wire.decode_fields(text))
            if problem:
                self.error("bad_config", problem, command)
            else:
                self.reply(command, self.config_pairs())
        elif command == wire.T_START:
            if self.ads is None:
                self.open_adc()
            if self.ads is None:
                self.error("no_adc", "cannot start: ADS1115 not found (" + self.adc_error + ")",
                           command)
                return
            self.seq = 0
            self.sent = 0
            self.stream_start = supervisor.ticks_ms()
            self.next_due = self.stream_start
            self.saturated = False
            self.streaming = True
            self.reply(command, [("seq", 0)] + self.config_pairs())
        elif command == wire.T_STOP:
            self.streaming = False
            self.reply(command, [("sent", self.sent)])
        elif command == wire.T_STATUS:
            self.reply(command, self.status_pairs())
        elif command == wire.T_PING:
            self.reply(command, [("t", supervisor.ticks_ms())] + list(wire.decode_fields(text).items()))
        else:
            self.error("unknown_cmd", "unknown command", command)

    def configure(self, fields):
        rate = self.rate
        gain = self.gain
        channels = self.channels
        supply_every = self.supply_every
        period_ms = self.period_ms
        contact = self.contact_enabled
        try:
            for key in fields:
                value = fields[key]
                if key == "rate":
                    rate = int(value)
                    if rate not in wire.RATES_SPS:
                        return "rate must be one of 8 16 32 64 128 250 475 860"
                elif key == "gain":
                    gain = value
                    if gain not in _GAINS:
                        return "gain must be one of 2/3 1 2 4 8 16"
                elif key == "channels":
                    channels = value
                    if channels not in ("0", "01", "012"):
                        return "channels must be 0, 01 or 012"
                elif key == "supply_every":
                    supply_every = int(value)
                    if supply_every < 1 or supply_every > 1000:
                        return "supply_every must be 1..1000"
                elif key == "period_ms":
                    period_ms = int(value)
                    if period_ms < 0 or period_ms > 60000:
                        return "period_ms must be 0..60000"
                elif key == "contact":
                    contact = value not in ("0", "false", "no", "off")
                else:
                    return "unknown setting " + key
        except ValueError:
            return "not a number: " + key
        if self.streaming:
            return "stop streaming before configuring"
        try:
            if self.ads is not None:
                self.ads.gain = _GAINS[gain]
                self.ads.data_rate = rate
        except OSError as exc:
            self.i2c_errors += 1
            return "I2C error while configuring the ADS1115: " + str(exc)
        self.rate = rate
        self.gain = gain
        self.channels = channels
        self.supply_every = supply_every
        self.period_ms = period_ms
        self.contact_enabled = contact
        self.update_thresholds()
        return ""

    def status_pairs(self):
        now = supervisor.ticks_ms()
        elapsed = ticks_diff(now, self.stream_start)
        # a float: sent * 1000 would overflow the M0's small ints after a million frames
        rate = self.sent * 1000.0 / elapsed if (self.streaming and elapsed > 0) else 0.0
        return [("streaming", 1 if self.streaming else 0), ("sent", self.sent),
                ("total", self.total), ("i2c_errors", self.i2c_errors),
                ("sat_events", self.sat_events), ("bad_frames", self.bad_frames),
                ("adc", "ads1115" if self.ads is not None else "missing"),
                ("uptime_ms", ticks_diff(now, self.boot_ms)),
                ("rate_sps", "%.1f" % rate),
                ("mem_free", gc.mem_free())]

    # -- streaming ----------------------------------------------------------------------
    def sample(self):
        now = supervisor.ticks_ms()
        if self.period_ms:
            wait = ticks_diff(self.next_due, now)
            if wait > 0:
                self.poll(wait / 1000 if wait < 20 else 0.02)
                return
            self.next_due = (self.next_due + self.period_ms) & TICKS_MASK
            if ticks_diff(now, self.next_due) > self.period_ms:
                self.next_due = now  # fell behind (stall): do not burst to catch up
        inputs = self.inputs
        channels = self.channels
        flags = 0
        try:
            a0 = inputs[0].value
            a1 = inputs[1].value if channels != "0" else 0
            if channels == "012" and (self.seq % self.supply_every) == 0:
                self.a2 = inputs[2].value
                flags = wire.FLAG_SUPPLY_FRESH
        except OSError:
            self.i2c_errors += 1
            self.error("i2c", "I2C error reading the ADS1115", None)
            return
        if self.contact_enabled and not self.contact.value:
            flags |= wire.FLAG_CONTACT
        if a0 >= self.sat_high or a0 <= self.sat_low:
            if not self.saturated:
                self.saturated = True
                self.sat_events += 1
                self.error("saturated", "force sensor at the end of its range", None)
        elif self.saturated:
            self.saturated = False
        a2 = self.a2 if channels == "012" else 0
        wire.pack_sample(self.buf, self.seq, now, a0, a1, a2, flags)
        self.port.write(self.buf)
        self.seq = (self.seq + 1) & SEQ_MASK
        self.sent = (self.sent + 1) & SEQ_MASK  # counters wrap like seq: no long ints here
        self.total = (self.total + 1) & SEQ_MASK

    def step(self):
        if self.streaming:
            self.sample()
            if self.port.in_waiting:
                self.poll(0)
        else:
            if self.ads is None and ticks_diff(supervisor.ticks_ms(), self.last_adc_try) > ADC_RETRY_MS:
                self.open_adc()
            self.poll(0.05)


def report_crash(port, exc):
    # Used before a Rig exists (its set-up failed), so there is no rate limit: callers sleep.
    try:
        port.write(wire.pack_text(wire.T_ERROR, wire.encode_fields(
            [("code", "crash"), ("msg", type(exc).__name__ + ": " + str(exc))])))
    except Exception:  # the port itself may be the problem; keep trying later
        pass


def main():
    port = usb_cdc.data
    if port is None:
        print("station-rig: the usb_cdc data channel is off; copy boot.py to CIRCUITPY and reset")
        while True:
            time.sleep(1)
    rig = None
    # The firmware reports and carries on; it never dies silently. Even the set-up is retried,
    # and a stream goes on after an unexpected exception (its seq stays continuous).
    while True:
        try:
            if rig is None:
                rig = Rig(port)
                rig.boot_notice()
            rig.step()
        except MemoryError:
            gc.collect()
            try:
                if rig is not None:
                    rig.error("memory", "out of memory; collected", None)
            except MemoryError:
                pass
        except Exception as exc:
            if rig is None:
                report_crash(port, exc)
            else:
                try:
                    rig.error("crash", type(exc).__name__ + ": " + str(exc), None)
                except Exception:
                    pass
            try:
                print("station-rig error:", repr(exc))
            except Exception:
                pass
            time.sleep(0.1 if rig is not None else 1)


main()
