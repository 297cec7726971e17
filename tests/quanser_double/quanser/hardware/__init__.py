"""Test double of ``quanser.hardware`` (see tests/quanser_double/README.md)."""

from .enumerations import BufferOverflowMode, Clock, DigitalState
from .exceptions import HILError
from .hil import HIL

__all__ = ["HIL", "HILError", "Clock", "DigitalState", "BufferOverflowMode"]
