"""The enumerations of ``quanser.hardware`` the Aero 2 backend uses, with the
real API's values."""

__all__ = ["Clock", "DigitalState", "BufferOverflowMode"]


class Clock:
    __slots__ = ()
    SYSTEM_CLOCK_1 = -1
    HARDWARE_CLOCK_0 = 0
    HARDWARE_CLOCK_1 = 1


class DigitalState:
    LOW = 0
    HIGH = 1
    TRISTATE = 2
    NO_CHANGE = 3


class BufferOverflowMode:
    __slots__ = ()
    ERROR_ON_OVERFLOW = 0
    OVERWRITE_ON_OVERFLOW = 1
    DISCARD_ON_OVERFLOW = 2
    WAIT_ON_OVERFLOW = 3
    SYNCHRONIZED = 4
