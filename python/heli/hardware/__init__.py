"""Backends of the real-time loop: the :class:`Backend` interface, the
:class:`VirtualAero2` (the Rust plant in wall-clock time) and the
:class:`QuanserAero2` (Quanser's HIL API, imported only when opened).

``import heli`` does not import this package; importing it does not import
``quanser.hardware``."""

from __future__ import annotations

from .base import (
    AMPLIFIER_LIMIT, LED_FAULT, LED_RUNNING, LED_STOPPED, LED_WATCHDOG, PITCH_COUNTS_PER_REV,
    YAW_COUNTS_PER_REV, Backend, Reading,
)
from .quanser import DIGITAL_TWIN, QuanserAero2
from .virtual import VirtualAero2

__all__ = [
    "Backend", "Reading", "VirtualAero2", "QuanserAero2", "DIGITAL_TWIN",
    "AMPLIFIER_LIMIT", "PITCH_COUNTS_PER_REV", "YAW_COUNTS_PER_REV",
    "LED_RUNNING", "LED_STOPPED", "LED_WATCHDOG", "LED_FAULT",
]
