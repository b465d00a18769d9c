"""Host version of CircuitPython's ``usb_cdc``.

``enable`` is only honoured while boot.py runs; ``data`` is the rig's pseudo-terminal (through
the wire fault layer) when boot.py enabled it, else None, as on the board.
"""

console = None
data = None


def enable(*, console=True, data=False):
    _machine.usb_enable(console=console, data=data)
    return True


def disable():
    _machine.usb_enable(console=False, data=False)
    return True
