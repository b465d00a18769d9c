# What the rig does for each command (docs/protocol.md), and its reply.

import gc
import supervisor

import protocol
import settings


def handle(rig, command, text):
    kind = command + protocol.REPLY_OFFSET
    if command == protocol.T_IDENTIFY:
        rig.send(kind, rig.identity() + [("addr", hex(0x48)), ("seq_mod", protocol.SEQ_MODULUS),
                 ("ticks_mod", protocol.TICKS_MODULUS)] + rig.config_pairs())
    elif command == protocol.T_CONFIGURE:
        text = settings.configure(rig, protocol.decode_fields(text))
        if text:
            rig.error("bad_config", text, command)
        else:
            rig.send(kind, rig.config_pairs())
    elif command == protocol.T_START:
        if rig.ads is None:
            rig.open_adc()
        if rig.ads is None:
            rig.error("no_adc", "cannot start: ADS1115 not found: " + rig.adc_error, command)
            return
        rig.seq = 0
        rig.sent = 0
        rig.stream_start = rig.next_due = supervisor.ticks_ms()
        rig.saturated = False
        rig.streaming = True
        rig.send(kind, [("seq", 0)] + rig.config_pairs())
    elif command == protocol.T_STOP:
        rig.streaming = False
        rig.send(kind, [("sent", rig.sent)])
    elif command == protocol.T_STATUS:
        rig.send(kind, status(rig))
    elif command == protocol.T_PING:
        rig.send(kind, [("t", supervisor.ticks_ms())] + list(protocol.decode_fields(text).items()))
    else:
        rig.error("unknown_cmd", "unknown command", command)


def status(rig):
    # uptime: supervisor.ticks_ms() starts 65,536 ms before its wrap at 2**29
    now = supervisor.ticks_ms()
    n = protocol.ticks_diff(now, rig.stream_start)
    # a float: sent * 1000 would overflow the M0's small ints after a million frames
    rate = rig.sent * 1000.0 / n if (rig.streaming and n > 0) else 0.0
    return [("streaming", 1 if rig.streaming else 0), ("sent", rig.sent),
            ("total", rig.total), ("i2c_errors", rig.i2c_errors),
            ("sat_events", rig.sat_events), ("bad_frames", rig.bad_frames),
            ("adc", "ads1115" if rig.ads is not None else "missing"),
            ("uptime_ms", protocol.ticks_diff(now, 0x1FFF0000)),
            ("rate_sps", "%.1f" % rate), ("mem_free", gc.mem_free())]
