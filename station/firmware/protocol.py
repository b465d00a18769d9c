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

import array
import struct

PROTOCOL_VERSION = 1
FIRMWARE_NAME = "station-rig"
FIRMWARE_VERSION = "1.1.0"

SYNC0 = 0xA5
SYNC1 = 0x5A
HEADER_LEN = 4
OVERHEAD = HEADER_LEN + 2  # and the CRC
MAX_PAYLOAD = 250

# Host -> device commands (upper case); the device answers with the lower-case letter.
T_IDENTIFY = 0x49  # "I"
T_CONFIGURE = 0x43  # "C"
T_START = 0x47  # "G" (go)
T_STOP = 0x48  # "H" (halt)
T_STATUS = 0x51  # "Q" (query)
T_PING = 0x50  # "P"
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


# Every frame type a station speaks: sample, boot, error, the commands and their replies.
KNOWN_TYPES = bytes((T_SAMPLE, T_BOOT, T_ERROR, T_IDENTIFY, T_CONFIGURE, T_START, T_STOP,
                     T_STATUS, T_PING))
KNOWN_TYPES += bytes(i + REPLY_OFFSET for i in KNOWN_TYPES[3:])

# The CRC's table for one nibble (4 bits) at a time: two look-ups per byte, and 16 entries
# instead of 256. The board compiles this file into its ~17.8 KB heap, and every distinct
# name in it stays there as a qstr: so the code here is short, reuses its few local names,
# and is documented in comments (a docstring costs heap while the file compiles).
CRC_TABLE = array.array("H", range(16))
for i in range(16):
    crc = i << 12
    for _ in range(4):
        crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    CRC_TABLE[i] = crc
del i, crc


# end - start in ms for two ticks_ms values (wrapping at TICKS_MODULUS), signed
def ticks_diff(end, start):
    n = (end - start) & 0x1FFFFFFF
    return n - 0x20000000 if n & 0x10000000 else n


# CRC-16/CCITT-FALSE of buf[start:end] (no slice is made; allocates nothing)
def crc16(buf, start=0, end=None):
    crc = 0xFFFF
    for i in range(start, len(buf) if end is None else end):
        crc = ((crc << 4) & 0xFFFF) ^ CRC_TABLE[(crc >> 12) ^ (buf[i] >> 4)]
        crc = ((crc << 4) & 0xFFFF) ^ CRC_TABLE[(crc >> 12) ^ (buf[i] & 0x0F)]
    return crc


# Write sync, length and CRC around a payload of n bytes already at buf[4:4 + n] (buf[2]
# holds the frame type); returns the frame length in bytes.
def seal(buf, n):
    buf[0] = SYNC0
    buf[1] = SYNC1
    buf[3] = n
    n += HEADER_LEN
    crc = crc16(buf, 2, n)
    buf[n] = crc >> 8
    buf[n + 1] = crc & 0xFF
    return n + 2


# A reusable sample frame buffer: allocate it once, then pack_sample into it.
def new_sample_buffer():
    buf = bytearray(SAMPLE_FRAME_LEN)
    buf[2] = T_SAMPLE
    return buf


# Fill a buffer from new_sample_buffer() in place; allocates nothing.
def pack_sample(buf, seq, ticks_ms, a0, a1, a2, flags):
    struct.pack_into(SAMPLE_FORMAT, buf, HEADER_LEN, seq, ticks_ms, a0, a1, a2, flags)
    return seal(buf, SAMPLE_PAYLOAD_LEN)


# A complete frame of the given type carrying ASCII text (commands, replies, errors, boot
# notices); text beyond MAX_PAYLOAD bytes is cut.
def pack_text(kind, text):
    text = text.encode()
    n = min(len(text), MAX_PAYLOAD)
    buf = bytearray(OVERHEAD + n)
    buf[2] = kind
    for i in range(n):  # no slice assignment: small builds may lack it
        buf[HEADER_LEN + i] = text[i]
    seal(buf, n)
    return buf


# "k=v;k=v" from a sequence of (key, value) pairs; ";" in values becomes ","
def encode_fields(pairs):
    return ";".join([str(key) + "=" + str(value).replace(";", ",") for key, value in pairs])


# The dict of a "k=v;k=v" payload (items without "=" map to "")
def decode_fields(text):
    fields = {}
    for text in text.split(";") if text else ():
        key, _, value = text.partition("=")
        fields[key] = value
    return fields


# Find the next frame in buf[start:end]. Returns (status, position, length): status 1 = a
# valid frame at position with that length; 0 = need more bytes (a possible frame starts at
# position); -1 = a corrupt candidate at position (bad length or CRC: skip one byte and scan
# again); 2 = no sync in the range (bytes before position are garbage, position itself may
# start a sync).
def scan(buf, start, end):
    for i in range(start, end - 1):
        if buf[i] == SYNC0 and buf[i + 1] == SYNC1:
            if end - i < HEADER_LEN:
                return 0, i, 0
            kind = buf[i + 2]
            n = buf[i + 3]
            if kind not in KNOWN_TYPES or n > MAX_PAYLOAD or (
                    kind == T_SAMPLE and n != SAMPLE_PAYLOAD_LEN):
                return -1, i, 0
            n += OVERHEAD
            if end - i < n:
                return 0, i, n
            if crc16(buf, i + 2, i + n - 2) != (buf[i + n - 2] << 8) | buf[i + n - 1]:
                return -1, i, n
            return 1, i, n
    i = max(start, end - 1)
    return 2, (i if i < end and buf[i] == SYNC0 else end), 0
