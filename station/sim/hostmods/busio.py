"""Host version of CircuitPython's ``busio.I2C`` on the rig's emulated I2C bus."""


class I2C:
    def __init__(self, scl, sda, *, frequency=100000, timeout=255):
        if not _machine.i2c_pullups:
            raise RuntimeError("No pull up found on SDA or SCL; check your wiring")
        self._bus = _machine.bus
        self._locked = False
        self._deinited = False
        self.frequency = frequency

    def _check(self):
        if self._deinited:
            raise ValueError("Object has been deinitialized and can no longer be used.")

    def try_lock(self):
        self._check()
        if self._locked:
            return False
        self._locked = True
        return True

    def unlock(self):
        self._locked = False

    def scan(self):
        self._check()
        return self._bus.scan()

    def writeto(self, address, buffer, *, start=0, end=None):
        self._check()
        self._bus.write(address, bytes(memoryview(buffer)[start:end]))

    def readfrom_into(self, address, buffer, *, start=0, end=None):
        self._check()
        view = memoryview(buffer)[start:end]
        view[:] = self._bus.read(address, len(view))

    def writeto_then_readfrom(
        self, address, buffer_out, buffer_in, *, out_start=0, out_end=None, in_start=0, in_end=None
    ):
        self.writeto(address, buffer_out, start=out_start, end=out_end)
        self.readfrom_into(address, buffer_in, start=in_start, end=in_end)

    def deinit(self):
        self._deinited = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.deinit()
