"""The backend interface of the real-time loop: one reading per period, two
rotor voltages written back, motor enable, the LED, a watchdog.

A backend is the machine as the loop sees it, in SI units: angles in rad,
rates in rad/s, voltages in V, currents in A, rotor speeds in rad/s. Channel maps, encoder
resolutions and hardware libraries stay inside the implementations
(:mod:`heli.hardware.virtual`, :mod:`heli.hardware.quanser`)."""

from __future__ import annotations

import abc
import math
from typing import NamedTuple

from ..errors import ConfigError

__all__ = [
    "Reading", "Backend", "AMPLIFIER_LIMIT", "PITCH_COUNTS_PER_REV", "YAW_COUNTS_PER_REV",
    "LED_RUNNING", "LED_STOPPED", "LED_WATCHDOG", "LED_FAULT", "counts_to_rad", "check_rate",
    "STOP_LATENCY_S", "MIN_RATE_HZ", "MAX_WATCHDOG_S",
]

#: The Aero 2 amplifier's absolute limit, V (IO.md: +-24 V maximum, +-18 V
#: recommended). No backend writes beyond it, whatever the scenario says.
AMPLIFIER_LIMIT = 24.0

#: Encoder resolutions of the Aero 2 in 4X quadrature (IO.md, "Channels").
PITCH_COUNTS_PER_REV = 2880
YAW_COUNTS_PER_REV = 4096

#: LED colours (r, g, b in 0..1), Quanser's convention: green while the loop
#: runs, red once stopped, blue after a watchdog expiry. Magenta is heli's
#: own: the safe stop could not confirm 0 V and motors off, and is waiting
#: for the watchdog to cut them (it turns blue when the watchdog has).
LED_RUNNING = (0.0, 1.0, 0.0)
LED_STOPPED = (1.0, 0.0, 0.0)
LED_WATCHDOG = (0.0, 0.0, 1.0)
LED_FAULT = (1.0, 0.0, 1.0)


#: The longest any wait of the real-time loop may last before it sees a stop
#: signal (Ctrl-C, SIGTERM) and goes to the safe stop, s.
STOP_LATENCY_S = 0.1
#: The lowest loop rate, Hz: one period is the stop latency, so a read that
#: blocks until the next hardware sample returns within it.
MIN_RATE_HZ = 1.0 / STOP_LATENCY_S
#: The longest watchdog timeout, s: after the loop stops feeding it, the
#: motors hold their last voltage at most this long.
MAX_WATCHDOG_S = 1.0


def counts_to_rad(counts_per_rev: int) -> float:
    """Radians per encoder count."""
    return 2.0 * math.pi / counts_per_rev


class Reading(NamedTuple):
    """One sample of the machine.

    ``t`` is the sample instant in s on the backend's own clock (the hardware
    clock's sample index over the rate, or wall-clock time since ``open``);
    ``theta``, ``psi`` pitch and yaw in rad; ``theta_dot``, ``psi_dot`` their
    rates in rad/s; ``currents`` the two motor currents in A; ``hardware_paced``
    is True when the read blocked until a hardware-timed sample (the read
    itself paces the loop); ``rotor_speeds`` the two rotors' speeds in rad/s
    (the tachometers 14000/14001; NaN where a backend has none)."""

    t: float
    theta: float
    psi: float
    theta_dot: float
    psi_dot: float
    currents: tuple[float, float]
    hardware_paced: bool
    rotor_speeds: tuple[float, float] = (math.nan, math.nan)


class Backend(abc.ABC):
    """A 2-DOF helicopter the loop can drive.

    Life cycle: ``open(rate_hz, watchdog_s)``, then per period ``read()`` and
    ``write(u1, u2)``; ``enable``, ``led`` at any time after open; ``close()``
    is idempotent and must leave the motors unpowered. The watchdog is the
    last defence: ``close(outputs_safe=False)``, for when 0 V and disable
    could not be confirmed, must not stop it. Backends are context managers
    (``close`` on exit)."""

    #: Short name for logs ("virtual", "quanser").
    name: str = "backend"

    @property
    @abc.abstractmethod
    def has_hardware_clock(self) -> bool:
        """True when ``read`` blocks until the next hardware-timed sample."""

    @abc.abstractmethod
    def open(self, rate_hz: float, watchdog_s: float) -> None:
        """Connect, zero the outputs, arm a watchdog of ``watchdog_s`` seconds
        (outputs to 0 V and motors disabled if not fed) and, for a hardware
        clock, start sampling at ``rate_hz``.

        Parameters
        ----------
        rate_hz : float
            The loop's rate, Hz.
        watchdog_s : float
            The watchdog's timeout, s.

        Raises
        ------
        HardwareError
            The device cannot be opened or configured.
        """

    @abc.abstractmethod
    def read(self) -> Reading:
        """The next sample; feeds the watchdog.

        Returns
        -------
        Reading
            Its instant, the angles and rates, the motor currents and the
            rotor speeds (NaN where a backend has none).

        Raises
        ------
        HardwareError
            The watchdog expired, or the read failed.
        """

    @abc.abstractmethod
    def write(self, u1: float, u2: float) -> None:
        """Write the rotor voltages.

        Parameters
        ----------
        u1 : float
            The pitch-side rotor (analog out 0), V.
        u2 : float
            The yaw-side rotor (analog out 1), V.
        """

    @abc.abstractmethod
    def enable(self, on: bool) -> None:
        """Enable or disable both motor amplifiers.

        Parameters
        ----------
        on : bool
            True enables, False disables.
        """

    @abc.abstractmethod
    def led(self, r: float, g: float, b: float) -> None:
        """Set the RGB LED.

        Parameters
        ----------
        r, g, b : float
            Each component, in 0..1.
        """

    @abc.abstractmethod
    def close(self, *, outputs_safe: bool = True) -> None:
        """Stop sampling and the watchdog, release the device. Idempotent.

        With ``outputs_safe=False`` (the caller could not confirm 0 V and the
        motors disabled) the watchdog is left running: the backend waits for
        it to expire, which puts the outputs in their expiration state (0 V,
        disabled), before releasing the device, and raises HardwareError if
        the expiry cannot be confirmed.

        Parameters
        ----------
        outputs_safe : bool, optional
            Whether the caller confirmed 0 V and the motors disabled.

        Raises
        ------
        HardwareError
            With ``outputs_safe=False``, the watchdog's expiry cannot be confirmed.
        """

    @property
    def is_open(self) -> bool:
        """Whether the device is open (``open`` succeeded, ``close`` not yet
        called): the safe stop writes only to an open one, since a board
        never opened drives nothing. A backend that does not say is taken to
        be open, so that the stop always tries."""
        return True

    def check_dependencies(self) -> None:
        """Raise :class:`~heli.errors.MissingDependencyError` if what ``open``
        needs is not installed; the loop calls it before the log or the
        machine is touched. Nothing to check by default."""

    def describe(self) -> dict:
        """What the log's metadata records about this backend.

        Returns
        -------
        dict
            Its ``name`` and whether it has a hardware clock, at least.
        """
        return {"name": self.name, "hardware_clock": self.has_hardware_clock}

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_rate(rate_hz: float, watchdog_s: float) -> None:
    """ConfigError unless the sample rate and watchdog timeout are inside
    their physical bounds: ``rate_hz`` >= :data:`MIN_RATE_HZ` (so that no wait
    of the loop outlasts the stop latency), ``watchdog_s`` in (one period,
    :data:`MAX_WATCHDOG_S`] (a shorter one expires between two reads; a
    longer one leaves the motors live too long after the loop stops)."""
    if not (_number(rate_hz) and rate_hz >= MIN_RATE_HZ):
        raise ConfigError("rate_hz", rate_hz, f"rate_hz must be a finite number >= {MIN_RATE_HZ:g} Hz "
                          f"(a period of at most {STOP_LATENCY_S:g} s, the stop latency), got {rate_hz!r}")
    if not (_number(watchdog_s) and 1.0 / rate_hz < watchdog_s <= MAX_WATCHDOG_S):
        raise ConfigError("watchdog_s", watchdog_s, (
            f"watchdog_s must be longer than one period ({1.0 / rate_hz:g} s at {rate_hz:g} Hz) and at "
            f"most {MAX_WATCHDOG_S:g} s, got {watchdog_s!r}"))
