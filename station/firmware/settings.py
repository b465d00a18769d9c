# The configure command: check every setting, then apply them all (or none).

import protocol


# "" when applied, else why not. A valid configure ends a running stream: the session that
# started it has moved on, or is gone (a killed host never sent stop).
def configure(rig, fields):
    rate = rig.rate
    gain = rig.gain
    channels = rig.channels
    supply_every = rig.supply_every
    period_ms = rig.period_ms
    contact = rig.contact
    try:
        for key in fields:
            value = fields[key]
            if key == "rate":
                rate = int(value)
                if rate not in protocol.RATES_SPS:
                    return "rate must be one of 8 16 32 64 128 250 475 860"
            elif key == "gain":
                gain = value
                if gain not in protocol.GAIN_NAMES:
                    return "gain must be one of 2/3 1 2 4 8 16"
            elif key == "channels":
                channels = value
                if not channels or not "012".startswith(channels):  # 0, 01 or 012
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
    rig.streaming = False
    rig.rate = rate
    rig.gain = gain
    rig.channels = channels
    rig.supply_every = supply_every
    rig.period_ms = period_ms
    rig.contact = contact
    rig.apply_settings()
    return ""
