"""Host version of CircuitPython's ``gc`` (the host's own collector is left alone)."""

_FREE_BYTES = 18 * 1024  # a plausible free heap on a Trinket M0 with the firmware loaded


def collect():
    return None


def mem_free():
    return _FREE_BYTES


def mem_alloc():
    return 32 * 1024 - _FREE_BYTES


def enable():
    return None


def disable():
    return None


def isenabled():
    return True
