"""Host version of CircuitPython's ``supervisor``: ``ticks_ms`` runs on the rig's clock.

As on the board, ticks start about 65 s before their first wrap at 2**29, so the host's
unwrapping is exercised in every session longer than a minute.
"""

TICKS_PERIOD = 1 << 29
TICKS_START = TICKS_PERIOD - 65536


def ticks_ms():
    return (TICKS_START + _machine.ms_since_boot()) % TICKS_PERIOD


class _Runtime:
    @property
    def serial_connected(self):
        return _machine.link_connected()

    @property
    def usb_connected(self):
        return _machine.link_connected()

    @property
    def serial_bytes_available(self):
        return 0


runtime = _Runtime()


def reload():
    _machine.request_reload()


def set_next_code_file(filename, **kwargs):
    return None
