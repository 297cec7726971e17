"""The virtual Aero 2: the Rust plant (1)-(7) advanced in wall-clock time
between calls, behind the same interface as the real machine.

What it models:
- the amplifier's +-24 V limit and the scenario's dead zone (8), in that
  order, as the core's actuator does (``PlantSim``: saturation, then O(u));
- the scenario's wind (``[disturbance]``, docs/wind.md), from the core: the
  gusts on their own grid, restarted from their seed at each ``open``;
- encoder quantisation, 2880 (pitch) and 4096 (yaw) counts/rev, counted
  from the pose at ``open`` (where a real card's encoders are reset), the
  count being the nearest to the (noisy) true angle;
- rates: by default (``rates="model"``) the plant's true rates plus noise,
  standing in for the Aero 2's tachometer channels 14002/14003, which the
  card derives from encoder edge timing; ``rates="difference"`` gives the
  backward difference of the quantised angles between reads instead (one
  count over 1 ms is 2.2 rad/s in pitch: noisy, as on a real encoder);
- seeded Gaussian measurement noise on angles and rates;
- an input delay: a write takes effect ``input_delay`` s after it is made;
- motor enable and a watchdog: disabled or expired means 0 V at the rotors;
- the rotors of the scenario's ``[plant.rotor]`` (docs/twin.md): with
  ``model = "motor"`` (``PlantParams.aero2_twin``) the DC motors, the
  amplifier's lag and 2 A current limit and the propellers, whose armature
  currents and speeds are reported; otherwise the currents are the applied
  voltage over ``motor_resistance`` (a stand-in) and the speeds the
  steady-state ones of what the plant receives (the tachometers 14000/14001).

Every ``write``, ``enable`` and ``led`` call is recorded with its time, so a
test can check the last thing the machine was told."""

from __future__ import annotations

import collections
import json
import math
import time
from collections.abc import Callable
from typing import cast

import numpy as np

from .. import _core
from ..config import Scenario
from ..config.coerce import seed_of
from ..errors import ConfigError, HardwareError
from .base import (
    AMPLIFIER_LIMIT, PITCH_COUNTS_PER_REV, YAW_COUNTS_PER_REV, Backend, Reading, check_rate,
    counts_to_rad,
)

__all__ = ["VirtualAero2"]

#: Stand-in armature resistance for the reported currents, ohm.
MOTOR_RESISTANCE = 8.4

_RAD_PER_COUNT = (counts_to_rad(PITCH_COUNTS_PER_REV), counts_to_rad(YAW_COUNTS_PER_REV))


def _pair(name: str, value: float | tuple[float, float]) -> tuple[float, float]:
    """A per-channel (pitch, yaw) non-negative finite pair; a scalar is broadcast."""
    pair = (value, value) if isinstance(value, (int, float)) else tuple(value)
    if len(pair) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 for v in pair):
        raise ConfigError(name, value, f"{name} must be a number >= 0 or two of them, got {value!r}")
    return (float(pair[0]), float(pair[1]))


class VirtualAero2(Backend):
    """A simulated Aero 2 running in real time (see the module docstring).

    ``scenario`` gives the true plant (``scenario.plant``), the dead zone and
    the initial state ``simulation.x0``; RK4 sub-steps are at most
    ``simulation.dt``. ``dead_zone=False`` removes the machine's dead zone
    (when the loop injects one in software). ``clock`` is the time source
    (seconds, monotonic); tests pass a fake one. ``history`` bounds the
    recorded calls (None: keep all)."""

    name = "virtual"

    def __init__(self, scenario: Scenario, *, position_noise: float | tuple[float, float] = 0.0,
                 rate_noise: float | tuple[float, float] = 0.0, seed: int = 0,
                 input_delay: float = 0.0, rates: str = "model", dead_zone: bool = True,
                 voltage_limit: float = AMPLIFIER_LIMIT, motor_resistance: float = MOTOR_RESISTANCE,
                 history: int | None = None, clock: Callable[[], float] = time.perf_counter) -> None:
        if rates not in ("model", "difference"):
            raise ConfigError("rates", rates, f"rates must be 'model' or 'difference', got {rates!r}")
        if not (math.isfinite(input_delay) and input_delay >= 0):
            raise ConfigError("input_delay", input_delay, f"input_delay must be >= 0 s, got {input_delay!r}")
        if not (math.isfinite(voltage_limit) and 0 < voltage_limit <= AMPLIFIER_LIMIT):
            raise ConfigError("voltage_limit", voltage_limit,
                              f"voltage_limit must be in (0, {AMPLIFIER_LIMIT}] V, got {voltage_limit!r}")
        if not (math.isfinite(motor_resistance) and motor_resistance > 0):
            raise ConfigError("motor_resistance", motor_resistance,
                              f"motor_resistance must be > 0 ohm, got {motor_resistance!r}")
        self.position_noise = _pair("position_noise", position_noise)
        self.rate_noise = _pair("rate_noise", rate_noise)
        self.seed, self.input_delay, self.rates = seed_of("seed", seed), float(input_delay), rates
        self.voltage_limit, self.motor_resistance = float(voltage_limit), float(motor_resistance)
        machine = scenario.with_({
            "saturation.enabled": True, "saturation.limit": self.voltage_limit,
            "dead_zone.enabled": bool(dead_zone and scenario.dead_zone.enabled)})
        self._json = machine.to_json()
        self._plant = _core.PlantSim(self._json)
        self._clock = clock
        self._rng = np.random.default_rng(seed)
        #: Recorded calls: (t, u1, u2), (t, on), (t, r, g, b), (t, what); t in s since open.
        self.writes: collections.deque = collections.deque(maxlen=history)
        self.enables: collections.deque = collections.deque(maxlen=history)
        self.leds: collections.deque = collections.deque(maxlen=history)
        self.events: collections.deque = collections.deque(maxlen=history)
        self._t_open: float | None = None
        self._closed = False
        self._reset_outputs()

    def _reset_outputs(self) -> None:
        self._pending: collections.deque = collections.deque()  # (t_effective, (u1, u2))
        self._u = (0.0, 0.0)  # amplifier input now in effect
        self._enabled = False
        self._expired = False
        self._previous: tuple[float, float, float] | None = None  # (t, theta_q, psi_q)

    # -- the interface ----------------------------------------------------------------
    @property
    def has_hardware_clock(self) -> bool:
        return False

    @property
    def is_open(self) -> bool:
        return self._t_open is not None and not self._closed

    def open(self, rate_hz: float, watchdog_s: float) -> None:
        check_rate(rate_hz, watchdog_s)
        if self._closed:
            raise HardwareError("the virtual Aero 2 is closed; make a new one")
        self._plant = _core.PlantSim(self._json)
        self._reset_outputs()
        self._origin = self._plant.state[:2]  # the encoders are reset here, as the card's are
        self._watchdog_s = float(watchdog_s)
        now = self._clock()
        self._t_open = self._t_plant = self._t_fed = now
        self.events.append((0.0, "open"))

    def read(self) -> Reading:
        now = self._now_open("read")
        self._advance(now)
        if self._expired:
            raise HardwareError(f"the watchdog expired (no read for more than watchdog_s = "
                                f"{self._watchdog_s} s): outputs are at 0 V, motors disabled")
        self._t_fed = now
        theta, psi, theta_dot, psi_dot = self._plant.state
        noise_p, noise_r = self.position_noise, self.rate_noise
        if noise_p != (0.0, 0.0):
            theta, psi = theta + self._rng.normal(0.0, noise_p[0]), psi + self._rng.normal(0.0, noise_p[1])
        # the encoders count from where they were reset, the pose at open
        theta = self._origin[0] + round((theta - self._origin[0]) / _RAD_PER_COUNT[0]) * _RAD_PER_COUNT[0]
        psi = self._origin[1] + round((psi - self._origin[1]) / _RAD_PER_COUNT[1]) * _RAD_PER_COUNT[1]
        assert self._t_open is not None  # _now_open checked it
        t = now - self._t_open
        if self.rates == "difference":
            prev, self._previous = self._previous, (t, theta, psi)
            if prev is not None and t > prev[0]:
                dt = t - prev[0]
                theta_dot, psi_dot = (theta - prev[1]) / dt, (psi - prev[2]) / dt
            else:
                theta_dot, psi_dot = 0.0, 0.0
        if noise_r != (0.0, 0.0):
            theta_dot += self._rng.normal(0.0, noise_r[0])
            psi_dot += self._rng.normal(0.0, noise_r[1])
        currents = self._plant.currents
        if currents is None:
            applied = self._plant.actuate(self._effective())
            currents = (applied[0] / self.motor_resistance, applied[1] / self.motor_resistance)
        return Reading(t, theta, psi, theta_dot, psi_dot, currents, False, self._plant.rotor_speeds)

    def write(self, u1: float, u2: float) -> None:
        u1, u2 = float(u1), float(u2)
        now = self._clock()
        self.writes.append((self._rel(now), u1, u2))
        if not (math.isfinite(u1) and math.isfinite(u2)):
            raise HardwareError(f"refusing a non-finite rotor voltage: u = ({u1}, {u2})")
        if self._t_open is None or self._closed:
            return
        self._advance(now)
        if self.input_delay == 0.0:
            self._u = (u1, u2)
        else:
            self._pending.append((now + self.input_delay, (u1, u2)))

    def enable(self, on: bool) -> None:
        now = self._clock()
        self.enables.append((self._rel(now), bool(on)))
        if self._t_open is not None and not self._closed:
            self._advance(now)
        self._enabled = bool(on)

    def led(self, r: float, g: float, b: float) -> None:
        self.leds.append((self._rel(self._clock()), float(r), float(g), float(b)))

    def close(self, *, outputs_safe: bool = True) -> None:
        """Release the machine; a virtual amplifier switches off with it (the
        event records whether the caller had confirmed the outputs safe).

        Parameters
        ----------
        outputs_safe : bool, optional
            Whether the caller confirmed 0 V and the motors disabled.
        """
        if self._closed:
            return
        if self._t_open is not None:
            self._advance(self._clock())
        self.events.append((self._rel(self._clock()), "close" if outputs_safe else "close unconfirmed"))
        self._enabled = False
        self._closed = True

    def describe(self) -> dict:
        return {**super().describe(), "position_noise": self.position_noise,
                "rate_noise": self.rate_noise, "seed": self.seed, "input_delay": self.input_delay,
                "rates": self.rates, "voltage_limit": self.voltage_limit,
                "encoder_counts_per_rev": [PITCH_COUNTS_PER_REV, YAW_COUNTS_PER_REV],
                "dead_zone": json.loads(self._json)["dead_zone"]}

    # -- for tests and rehearsals -------------------------------------------------------
    @property
    def state(self) -> tuple[float, float, float, float]:
        """The true plant state (theta, psi, theta_dot, psi_dot), not quantised."""
        return self._plant.state

    @state.setter
    def state(self, x: tuple[float, float, float, float]) -> None:
        self._plant.state = cast(tuple[float, float, float, float], tuple(x))

    @property
    def watchdog_expired(self) -> bool:
        return self._expired

    @property
    def last_write(self) -> tuple[float, float] | None:
        return self.writes[-1][1:] if self.writes else None

    @property
    def last_enable(self) -> bool | None:
        return self.enables[-1][1] if self.enables else None

    @property
    def last_led(self) -> tuple[float, float, float] | None:
        return self.leds[-1][1:] if self.leds else None

    # -- internals -----------------------------------------------------------------------
    def _rel(self, now: float) -> float:
        return now - self._t_open if self._t_open is not None else 0.0

    def _now_open(self, what: str) -> float:
        if self._t_open is None or self._closed:
            raise HardwareError(f"{what}() on a virtual Aero 2 that is not open")
        return self._clock()

    def _effective(self) -> tuple[float, float]:
        return self._u if self._enabled and not self._expired else (0.0, 0.0)

    def _advance(self, now: float) -> None:
        """Run the plant from its last time to ``now``, switching the input at
        each delayed write's effective time and at the watchdog's expiry."""
        while self._t_plant < now:
            t_next = now
            if self._pending and self._pending[0][0] < t_next:
                t_next = self._pending[0][0]
            expiry = self._t_fed + self._watchdog_s
            if not self._expired and expiry < t_next:
                t_next = expiry
            if t_next > self._t_plant:
                self._plant.advance(self._effective(), t_next - self._t_plant)
            self._t_plant = t_next
            while self._pending and self._pending[0][0] <= t_next:
                self._u = self._pending.popleft()[1]
            if not self._expired and expiry <= t_next:
                self._expired = True
                self.events.append((self._rel(expiry), "watchdog expired"))
