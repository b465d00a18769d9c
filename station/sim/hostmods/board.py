"""Host version of CircuitPython's ``board`` for the Adafruit Trinket M0."""

board_id = "trinket_m0"


class Pin:
    def __init__(self, name):
        self.name = name

    def __repr__(self):
        return "board." + self.name


D0 = A2 = SDA = Pin("D0")
D1 = A0 = Pin("D1")
D2 = A1 = SCL = Pin("D2")
D3 = A3 = RX = Pin("D3")
D4 = A4 = TX = Pin("D4")
D13 = LED = Pin("D13")
APA102_MOSI = DOTSTAR_DATA = Pin("APA102_MOSI")
APA102_SCK = DOTSTAR_CI = Pin("APA102_SCK")

_i2c = None


def I2C():
    """The board's shared I2C bus on SCL/SDA (100 kHz), as board.I2C() on CircuitPython."""
    global _i2c
    if _i2c is None:
        _i2c = _modules["busio"].I2C(SCL, SDA)
    return _i2c
