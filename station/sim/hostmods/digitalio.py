"""Host version of CircuitPython's ``digitalio``; the contact pin reads the bench physics."""


class Direction:
    INPUT = "input"
    OUTPUT = "output"


class Pull:
    UP = "up"
    DOWN = "down"


class DriveMode:
    PUSH_PULL = "push_pull"
    OPEN_DRAIN = "open_drain"


class DigitalInOut:
    def __init__(self, pin):
        self.pin = pin
        self.direction = Direction.INPUT
        self.pull = None
        self._value = False

    def switch_to_input(self, pull=None):
        self.direction = Direction.INPUT
        self.pull = pull

    def switch_to_output(self, value=False, drive_mode=DriveMode.PUSH_PULL):
        self.direction = Direction.OUTPUT
        self._value = value

    @property
    def value(self):
        if self.direction == Direction.OUTPUT:
            return self._value
        # The contact switch closes to GND; with the pull-up an open switch reads high.
        if self.pin.name == _machine.contact_pin_name:
            closed = _machine.contact_closed()
            return (not closed) if self.pull == Pull.UP else False
        return self.pull == Pull.UP

    @value.setter
    def value(self, value):
        self._value = bool(value)

    def deinit(self):
        return None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.deinit()
