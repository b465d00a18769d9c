# Shape-Haptics Station rig firmware for the Adafruit Trinket M0 (CircuitPython 9/10).
#
# Reads an ADS1115 (0x48 on board.SDA/board.SCL) at register level (ads1115.py): A0 = force
# sensor 0-5 V output, A1 = slide-pot wiper, A2 = slide-pot supply. An optional contact
# switch closes board.D3 to GND. Speaks the station wire protocol (protocol.py,
# docs/protocol.md) on the usb_cdc data channel that boot.py enables; the console stays free
# for the REPL and tracebacks.
#
# CircuitPython compiles each .py file on the board, into the ~17.8 KB heap, and frees its
# parse tree before the next: so the firmware is split into files that compile small, and the
# big ones are compiled first, while the heap holds little else: this file, protocol.py,
# rig.py, then the small ones (a file is compiled when it is first imported, before the files
# it imports). docs/firmware.md has the figures.

import gc
import supervisor
import time
import usb_cdc

import protocol  # first: see above
from rig import Rig
import receive


# The main loop's step: a sample frame while streaming, else wait for commands. A frame
# allocates nothing: no bytes, slices, tuples or big ints (every int < 2**29); ads.read and
# pack_sample write into buffers allocated once.
def step(rig):
    now = supervisor.ticks_ms()
    if not rig.streaming:
        if rig.ads is None and protocol.ticks_diff(now, rig.next_due) > 0:
            rig.open_adc()  # no ADC: try again every second
        receive.poll(rig, 0.05)
        return
    if rig.period_ms:
        n = protocol.ticks_diff(rig.next_due, now)  # ms until the next frame is due
        if n > 0:
            receive.poll(rig, n / 1000 if n < 20 else 0.02)
            return
        rig.next_due = (rig.next_due + rig.period_ms) & 0x1FFFFFFF  # ticks wrap at 2**29
        if protocol.ticks_diff(now, rig.next_due) > rig.period_ms:
            rig.next_due = now  # fell behind (stall): do not burst to catch up
    ads = rig.ads
    n = len(rig.channels)
    flags = 0
    a1 = 0
    try:
        a0 = ads.read(0)
        if n > 1:
            a1 = ads.read(1)
        if n == 3 and (rig.seq % rig.supply_every) == 0:
            rig.a2 = ads.read(2)
            flags = protocol.FLAG_SUPPLY_FRESH
    except OSError:
        rig.i2c_errors += 1
        rig.error("i2c", "I2C error reading the ADS1115", None)
        n = 0  # no frame: its seq is not used, so the host sees no gap
    if n:
        if rig.contact and not rig.pin.value:
            flags |= protocol.FLAG_CONTACT
        if a0 >= rig.sat_high or a0 <= rig.sat_low:
            if not rig.saturated:
                rig.saturated = True
                rig.sat_events += 1
                rig.error("saturated", "force sensor at the end of its range", None)
        else:
            rig.saturated = False
        protocol.pack_sample(rig.buf, rig.seq, now, a0, a1, rig.a2 if n == 3 else 0, flags)
        rig.port.write(rig.buf)
        rig.seq = (rig.seq + 1) & 0x1FFFFFFF  # seq wraps at 2**29 (SEQ_MODULUS)
        rig.sent = (rig.sent + 1) & 0x1FFFFFFF  # counters wrap like seq: no long ints here
        rig.total = (rig.total + 1) & 0x1FFFFFFF
    if rig.port.in_waiting:
        receive.poll(rig, 0)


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
                rig.send(protocol.T_BOOT, rig.identity())
            step(rig)
        except MemoryError:
            gc.collect()
            try:
                if rig is not None:
                    rig.error("memory", "out of memory; collected", None)
            except MemoryError:
                pass
        except Exception as exc:
            try:
                if rig is None:  # its set-up failed: no rate limit (this loop sleeps 1 s)
                    port.write(protocol.pack_text(protocol.T_ERROR, protocol.encode_fields(
                        [("code", "crash"), ("msg", type(exc).__name__ + ": " + str(exc))])))
                else:
                    rig.error("crash", type(exc).__name__ + ": " + str(exc), None)
            except Exception:  # the port itself may be the problem; keep trying later
                pass
            try:
                print("station-rig error:", repr(exc))
            except Exception:
                pass
            time.sleep(0.1 if rig is not None else 1)


main()
