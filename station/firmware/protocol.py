# The station wire protocol: the one definition of the frame format.
#
# This file runs on the Trinket M0 (CircuitPython 9/10) AND is imported by the host
# (station.acquire.protocol). Keep it CircuitPython-compatible: no typing, no dataclasses,
# no f-strings, no json, and no integer that needs more than 30 bits (the M0 build has no
# long integers). docs/protocol.md describes the format for humans.
#
# Frame:  SYNC0 SYNC1 TYPE LEN PAYLOAD[LEN] CRC_HI CRC_LO
#   SYNC  0xA5 0x5A
#   TYPE  one ASCII letter (see the T_* constants)
#   LEN   payload length in bytes, 0..MAX_PAYLOAD
#   CRC   CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor)
#         over TYPE, LEN and PAYLOAD, big-endian. The host computes the same value with
#         binascii.crc_hqx(data, 0xFFFF).
# Sample payload (15 bytes, little-endian):
#   seq u32 (wraps at SEQ_MODULUS), ticks_ms u32 (wraps at TICKS_MODULUS),
#   a0 i16 force counts, a1 i16 pot wiper counts, a2 i16 pot supply counts, flags u8
#   (bit 0: contact closed, bit 1: a2 measured in this frame rather than repeated).
# Every other frame type carries ASCII "key=value;key=value" text.
# CircuitPython's struct module (MicroPython's) has pack_into/unpack_from with the "<"
# prefix and the I, h and B codes used here; ints stay below 2**30 so they are small ints.

import struct

PROTOCOL_VERSION = 1
FIRMWARE_NAME = "station-rig"
FIRMWARE_VERSION = "1.0.0"

SYNC0 = 0xA5
SYNC1 = 0x5A
HEADER_LEN = 4
CRC_LEN = 2
OVERHEAD = HEADER_LEN + CRC_LEN
MAX_PAYLOAD = 250

# Host -> device commands (upper case); the device answers with the lower-case letter.
T_IDENTIFY = 0x49  # "I"
T_CONFIGURE = 0x43  # "C"
T_START = 0x47  # "G" (go)
T_STOP = 0x48  # "H" (halt)
T_STATUS = 0x51  # "Q" (query)
T_PING = 0x50  # "P"
COMMAND_TYPES = (T_IDENTIFY, T_CONFIGURE, T_START, T_STOP, T_STATUS, T_PING)
REPLY_OFFSET = 0x20  # reply type = command type + 0x20 (ASCII lower case)

# Device -> host, unsolicited.
T_SAMPLE = 0x53  # "S"
T_BOOT = 0x42  # "B": the firmware (re)started; sequence numbers restart at 0
T_ERROR = 0x45  # "E": an error on the device, or a refused command (payload names it)

SAMPLE_FORMAT = "<IIhhhB"
SAMPLE_PAYLOAD_LEN = 15
SAMPLE_FRAME_LEN = OVERHEAD + SAMPLE_PAYLOAD_LEN

FLAG_CONTACT = 0x01
FLAG_SUPPLY_FRESH = 0x02

SEQ_MODULUS = 1 << 29
TICKS_MODULUS = 1 << 29  # supervisor.ticks_ms() wraps here

# Data rates of the ADS1115 in samples per second, and the gains the driver accepts
# (gain name on the wire -> full-scale range in volts).
RATES_SPS = (8, 16, 32, 64, 128, 250, 475, 860)
GAIN_NAMES = ("2/3", "1", "2", "4", "8", "16")
GAIN_FULL_SCALE_V = (6.144, 4.096, 2.048, 1.024, 0.512, 0.256)


def _make_table():
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            if crc & 0x8000:
                crc = ((crc << 1) ^ 0x1021) & 0xFFFF
            else:
                crc = (crc << 1) & 0xFFFF
        table.append(crc)
    return tuple(table)


CRC_TABLE = _make_table()


def crc16(buf, start=0, end=None):
    """CRC-16/CCITT-FALSE of buf[start:end] (no slice is made)."""
    if end is None:
        end = len(buf)
    crc = 0xFFFF
    table = CRC_TABLE
    for i in range(start, end):
        crc = ((crc << 8) & 0xFF00) ^ table[((crc >> 8) ^ buf[i]) & 0xFF]
    return crc


def is_known_type(frame_type):
    if frame_type == T_SAMPLE or frame_type == T_BOOT or frame_type == T_ERROR:
        return True
    for command in COMMAND_TYPES:
        if frame_type == command or frame_type == command + REPLY_OFFSET:
            return True
    return False


def seal(buf, payload_len):
    """Write sync, length and CRC around a payload already at buf[4:4 + payload_len].

    buf[2] must hold the frame type. Returns the frame length in bytes.
    """
    buf[0] = SYNC0
    buf[1] = SYNC1
    buf[3] = payload_len
    end = HEADER_LEN + payload_len
    crc = crc16(buf, 2, end)
    buf[end] = crc >> 8
    buf[end + 1] = crc & 0xFF
    return end + CRC_LEN


def new_sample_buffer():
    """A reusable sample frame buffer (allocate once, then pack_sample into it)."""
    buf = bytearray(SAMPLE_FRAME_LEN)
    buf[2] = T_SAMPLE
    return buf


def pack_sample(buf, seq, ticks_ms, a0, a1, a2, flags):
    """Fill a buffer from new_sample_buffer() in place; allocates nothing."""
    struct.pack_into(SAMPLE_FORMAT, buf, HEADER_LEN, seq, ticks_ms, a0, a1, a2, flags)
    return seal(buf, SAMPLE_PAYLOAD_LEN)


def pack_text(frame_type, text):
    """A complete frame carrying ASCII text (commands, replies, errors, boot notices)."""
    data = text.encode()
    if len(data) > MAX_PAYLOAD:
        data = data[:MAX_PAYLOAD]
    buf = bytearray(OVERHEAD + len(data))
    buf[2] = frame_type
    for i in range(len(data)):  # no slice assignment: small builds may lack it
        buf[HEADER_LEN + i] = data[i]
    seal(buf, len(data))
    return buf


def encode_fields(pairs):
    """"k=v;k=v" from a sequence of (key, value) pairs; ";" in values becomes ","."""
    parts = []
    for key, value in pairs:
        parts.append(str(key) + "=" + str(value).replace(";", ","))
    return ";".join(parts)


def decode_fields(text):
    """The dict of a "k=v;k=v" payload (items without "=" map to "")."""
    fields = {}
    if not text:
        return fields
    for part in text.split(";"):
        eq = part.find("=")
        if eq < 0:
            fields[part] = ""
        else:
            fields[part[:eq]] = part[eq + 1:]
    return fields


def scan(buf, start, end):
    """Find the next frame in buf[start:end].

    Returns (status, position, length): status 1 = a valid frame at position with that
    length; 0 = need more bytes (a possible frame starts at position); -1 = a corrupt
    candidate at position (bad length or CRC: skip one byte and scan again); 2 = no sync
    in the range (bytes before position are garbage, position itself may start a sync).
    """
    i = start
    while i < end - 1:
        if buf[i] == SYNC0 and buf[i + 1] == SYNC1:
            if end - i < HEADER_LEN:
                return 0, i, 0
            frame_type = buf[i + 2]
            payload_len = buf[i + 3]
            if not is_known_type(frame_type) or payload_len > MAX_PAYLOAD:
                return -1, i, 0
            if frame_type == T_SAMPLE and payload_len != SAMPLE_PAYLOAD_LEN:
                return -1, i, 0
            length = OVERHEAD + payload_len
            if end - i < length:
                return 0, i, length
            crc = (buf[i + length - 2] << 8) | buf[i + length - 1]
            if crc16(buf, i + 2, i + length - 2) != crc:
                return -1, i, length
            return 1, i, length
        i += 1
    if i < end and buf[i] != SYNC0:
        i += 1
    return 2, i, 0
