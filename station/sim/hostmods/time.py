"""Host version of CircuitPython's ``time`` on the Trinket M0, on the rig's clock.

Like the M0 build (no long integers), ``monotonic_ns`` raises NotImplementedError.
"""


def sleep(seconds):
    _machine.sleep(seconds)


def monotonic():
    return _machine.clock.now_s()


def monotonic_ns():
    raise NotImplementedError("no long integer support")


def time():
    return int(_machine.clock.now_s())
