"""The safety layer of the real-time loop: limits, guards on every input and
output, the safe stop every exit path ends with, and the stop signals.

The safe stop is, in this order: 0 V on both rotors, motors disabled, LED red,
backend closed. Each step is attempted even if an earlier one failed. The
watchdog is the last defence: it is stopped only once 0 V and disable were
confirmed; otherwise it is left to expire and cut the outputs."""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..config import Scenario
from ..errors import ConfigError, HeliError
from ..hardware.base import (
    AMPLIFIER_LIMIT, LED_FAULT, LED_STOPPED, MAX_WATCHDOG_S, Backend, Reading,
)

__all__ = [
    "SafetyError", "SafetyLimits", "OverrunBudget", "guard_reading", "guard_command", "safe_stop",
    "StopRecord", "StopSignals",
]

#: Default pitch envelope, rad: the Section V reference swings 0.28 rad and a
#: fault transient adds its 1/lambda share (0.28 / 0.7 = 0.4 rad); 0.9 rad
#: (52 deg) leaves room for that and stops well before the pitch end stops.
PITCH_LIMIT = 0.9
#: Default yaw envelope, rad: the reference swings 0.33 rad; 1.5 rad (86 deg)
#: catches a runaway yaw long before the cable or a bystander does.
YAW_LIMIT = 1.5
#: Default watchdog timeout, s: the HIL docs' example (100 samples at 1 kHz).
WATCHDOG_S = 0.1
#: Default overrun budget: the run stops when more than this fraction of the
#: periods in the last ``overrun_window`` s overran. A single stall (a page
#: fault, a busy neighbour) makes a short burst of late periods while the loop
#: catches up; a loop that cannot keep up overruns nearly every period.
OVERRUN_BUDGET = 0.5
#: Window of the overrun budget, s.
OVERRUN_WINDOW = 1.0


class SafetyError(HeliError):
    """The loop stopped to protect the machine: ``field`` names the guarded
    quantity, ``value`` its offending value."""

    def __init__(self, field: str, value: object, message: str) -> None:
        super().__init__(field, value, message)
        self.field, self.value, self.message = field, value, message

    def __str__(self) -> str:
        return self.message


def _positive(name: str, v: float, upper: float = math.inf) -> float:
    if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 < v <= upper):
        bound = f" and <= {upper}" if math.isfinite(upper) else ""
        raise ConfigError(name, v, f"{name} must be a finite number > 0{bound}, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class SafetyLimits:
    """What the loop enforces. ``voltage_limit`` (V, per rotor) clamps every
    write and may not exceed the amplifier's 24 V; ``pitch_limit``,
    ``yaw_limit`` (rad) bound |theta|, |psi| of the healthy measurement;
    ``overrun_budget`` (a fraction in (0, 1], None: no budget) of overrunning
    periods within the last ``overrun_window`` s stops the run; ``watchdog_s``
    (at most :data:`heli.hardware.base.MAX_WATCHDOG_S`) arms the backend's
    watchdog."""

    voltage_limit: tuple[float, float] = (AMPLIFIER_LIMIT, AMPLIFIER_LIMIT)
    pitch_limit: float = PITCH_LIMIT
    yaw_limit: float = YAW_LIMIT
    overrun_budget: float | None = OVERRUN_BUDGET
    overrun_window: float = OVERRUN_WINDOW
    watchdog_s: float = WATCHDOG_S

    def __post_init__(self) -> None:
        v = self.voltage_limit
        pair = (v, v) if isinstance(v, (int, float)) else tuple(v)
        if len(pair) != 2:
            raise ConfigError("safety.voltage_limit", v,
                              f"safety.voltage_limit must be one or two numbers, got {v!r}")
        object.__setattr__(self, "voltage_limit", tuple(
            _positive("safety.voltage_limit", x, AMPLIFIER_LIMIT) for x in pair))
        _positive("safety.pitch_limit", self.pitch_limit)
        _positive("safety.yaw_limit", self.yaw_limit)
        _positive("safety.watchdog_s", self.watchdog_s, MAX_WATCHDOG_S)
        _positive("safety.overrun_window", self.overrun_window)
        if self.overrun_budget is not None:
            _positive("safety.overrun_budget", self.overrun_budget, 1.0)

    @classmethod
    def for_scenario(cls, scenario: Scenario, **overrides) -> SafetyLimits:
        """Defaults, with the scenario's saturation limit (when enabled) as the
        voltage limit, capped at the amplifier's 24 V.

        Parameters
        ----------
        scenario : Scenario
            The scenario to run.
        **overrides
            Fields to set instead (``pitch_limit=0.5``).

        Returns
        -------
        SafetyLimits
            The limits.
        """
        sat = scenario.saturation
        limit = tuple(min(x, AMPLIFIER_LIMIT) for x in sat.limit) if sat.enabled else (AMPLIFIER_LIMIT,) * 2
        return cls(**{"voltage_limit": limit, **overrides})

    def to_dict(self) -> dict:
        """The limits as plain data, as a log's header records them.

        Returns
        -------
        dict
            Every field by name; ``voltage_limit`` as a list.
        """
        return {"voltage_limit": list(self.voltage_limit), "pitch_limit": self.pitch_limit,
                "yaw_limit": self.yaw_limit, "overrun_budget": self.overrun_budget,
                "overrun_window": self.overrun_window, "watchdog_s": self.watchdog_s}


class OverrunBudget:
    """Counts overruns over the last ``window`` periods (a ring buffer);
    ``add`` raises SafetyError once more than ``fraction`` of them overran."""

    def __init__(self, limits: SafetyLimits, rate_hz: float) -> None:
        self.fraction = limits.overrun_budget
        self.window = max(1, math.ceil(limits.overrun_window * rate_hz))
        self._ring = bytearray(self.window)
        self._i = 0
        self.count = 0  # overruns in the window

    def add(self, overran: bool, t: float) -> None:
        if self.fraction is None:
            return
        self.count += overran - self._ring[self._i]
        self._ring[self._i] = overran
        self._i = (self._i + 1) % self.window
        if self.count > self.fraction * self.window:
            raise SafetyError("overruns", self.count, (
                f"overrun budget exceeded at t = {t:.4f} s: {self.count} of the last {self.window} "
                f"periods overran (safety.overrun_budget = {self.fraction} of safety.overrun_window)"))


_READING_FIELDS = ("t", "theta", "psi", "theta_dot", "psi_dot")


def guard_reading(r: Reading, limits: SafetyLimits, t: float) -> None:
    """SafetyError unless every field of ``r`` is finite and the angles are
    inside the envelope."""
    isfinite = math.isfinite
    if not (isfinite(r.t) and isfinite(r.theta) and isfinite(r.psi) and isfinite(r.theta_dot)
            and isfinite(r.psi_dot) and isfinite(r.currents[0]) and isfinite(r.currents[1])):
        for name, v in (*zip(_READING_FIELDS, r[:5]), ("currents", r.currents)):
            if not all(map(isfinite, v if isinstance(v, tuple) else (v,))):
                raise SafetyError(f"reading.{name}", v, f"non-finite input at t = {t:.4f} s: reading.{name} = {v}")
    if abs(r.theta) > limits.pitch_limit:
        raise SafetyError("theta", r.theta, f"pitch left the envelope at t = {t:.4f} s: |theta| = "
                          f"{abs(r.theta):.4f} rad > safety.pitch_limit = {limits.pitch_limit} rad")
    if abs(r.psi) > limits.yaw_limit:
        raise SafetyError("psi", r.psi, f"yaw left the envelope at t = {t:.4f} s: |psi| = "
                          f"{abs(r.psi):.4f} rad > safety.yaw_limit = {limits.yaw_limit} rad")


def guard_command(u1: float, u2: float, t: float) -> None:
    """SafetyError unless the controller's command is finite."""
    if not (math.isfinite(u1) and math.isfinite(u2)):
        bad = "u1" if not math.isfinite(u1) else "u2"
        raise SafetyError(bad, u1 if bad == "u1" else u2,
                          f"non-finite output at t = {t:.4f} s: {bad} = {u1 if bad == 'u1' else u2}")


@dataclass
class StopRecord:
    """What the safe stop did, for the log's end record and the report.

    ``zero_volts``, ``disabled``: whether the 0 V and the disable writes were
    confirmed (a write that returned without error, within
    ``SAFE_WRITE_TRIES`` tries). ``led``: the colour set (None if that write
    failed). ``watchdog``: "stopped" (outputs confirmed safe, then the
    watchdog was stopped and the backend closed), "expired" (outputs not
    confirmed: the watchdog was left running and its expiry, which puts 0 V
    and disable on the outputs, was confirmed before the backend was
    released), "not armed" (the backend was never opened: nothing was
    driven, nothing written) or "unknown" (closing failed). ``errors``:
    every failure."""

    zero_volts: bool = False
    disabled: bool = False
    led: tuple[float, float, float] | None = None
    watchdog: str = "unknown"
    errors: list[str] = field(default_factory=list)
    #: A KeyboardInterrupt that arrived during the stop, held for the caller
    #: to re-raise once the stop is recorded.
    interrupt: BaseException | None = field(default=None, repr=False)

    @property
    def outputs_safe(self) -> bool:
        return (self.zero_volts and self.disabled) or self.watchdog == "not armed"

    def to_dict(self) -> dict:
        return {"zero_volts": self.zero_volts, "disabled": self.disabled,
                "led": None if self.led is None else list(self.led), "watchdog": self.watchdog,
                "errors": list(self.errors)}


#: Tries of each safe write (0 V, disable) before the stop gives up on it.
SAFE_WRITE_TRIES = 3
#: Pause between two tries, s.
SAFE_WRITE_PAUSE = 0.002


def safe_stop(backend: Backend, tries: int = SAFE_WRITE_TRIES) -> StopRecord:
    """0 V, motors off, LED, close; every step attempted, the two safe writes
    up to ``tries`` times each. Only when both are confirmed is the LED set
    red and the backend closed normally (which stops the watchdog). If either
    failed, the LED is set to :data:`LED_FAULT` and the backend is closed with
    ``outputs_safe=False``: the watchdog, the last defence, is left to expire
    and cut the outputs. A KeyboardInterrupt during a step is held until all
    steps ran, then handed back as ``interrupt`` for the caller to re-raise.
    A backend that is not open (never opened, or its ``open`` failed and
    released the device) drives nothing: nothing is written to it."""
    if not backend.is_open:
        return StopRecord(watchdog="not armed")
    rec = StopRecord()
    held: list[BaseException] = []

    def attempt(what: str, step: Callable[[], object], n: int = 1) -> bool:
        for k in range(n):
            if k:
                time.sleep(SAFE_WRITE_PAUSE)
            try:
                step()
                return True
            except KeyboardInterrupt as e:  # finish making the machine safe first
                held.append(e)
                last: BaseException = e
            except Exception as e:  # noqa: BLE001 - every step is attempted
                last = e
        tried = f" (tried {n} times)" if n > 1 else ""
        rec.errors.append(f"{what}{tried}: {type(last).__name__}: {last}")
        return False

    rec.zero_volts = attempt("write 0 V", lambda: backend.write(0.0, 0.0), tries)
    rec.disabled = attempt("disable the motors", lambda: backend.enable(False), tries)
    colour = LED_STOPPED if rec.outputs_safe else LED_FAULT
    if attempt("set the LED", lambda: backend.led(*colour)):
        rec.led = colour
    safe = rec.outputs_safe
    if attempt("close the backend", lambda: backend.close(outputs_safe=safe)):
        rec.watchdog = "stopped" if safe else "expired"
    rec.interrupt = held[0] if held else None
    return rec


class StopSignals:
    """While active (main thread only), SIGINT and SIGTERM request a stop: the
    loop ends at its next period and makes the machine safe. A second signal
    while the loop still runs raises KeyboardInterrupt (for a blocked read);
    once ``shutting_down`` is set, signals only record themselves."""

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.signum: int | None = None
        self.shutting_down = False
        self._previous: dict[int, Any] = {}

    @property
    def requested(self) -> bool:
        return self.signum is not None

    @property
    def reason(self) -> str:
        return "terminated" if self.signum == signal.SIGTERM else "interrupted"

    def _handle(self, signum: int, frame: object) -> None:
        if self.signum is not None and not self.shutting_down:
            raise KeyboardInterrupt(f"second stop signal ({signal.Signals(signum).name})")
        if self.signum is None:
            self.signum = signum

    def __enter__(self) -> StopSignals:
        if self.enabled and threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()
