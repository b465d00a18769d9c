"""Host version of CircuitPython's ``micropython`` module."""


def const(value):
    """Compile-time constant on the board; the value itself on the host."""
    return value


def native(function):
    return function


def viper(function):
    return function
