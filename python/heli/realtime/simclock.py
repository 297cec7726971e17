"""A simulated clock for rehearsals faster than real time (``heli run
--backend virtual --clock simulated``, docs/realtime.md, "Rehearsal on a
simulated clock").

The loop code is unchanged: the same pacer, safety layer, gap crossing and
log. Only the clock it reads and the sleep it calls are replaced: the
simulated time is the host's ``perf_counter`` plus every sleep the loop asked
for, which is skipped. So the loop's own work (the controller's step, the
plant's advance, the log) takes its real time, and the waits between periods
take none: a run goes as fast as the CPU allows.

Timing jitter can be injected, seeded, into each wake-up:

- ``latency``: each sleep wakes late by a draw from ``"exponential:MEAN"``
  (mean MEAN s, a long tail like a kernel's wake-up latency) or
  ``"uniform:MAX"`` (uniform on [0, MAX] s);
- ``stalls``: ``"P:DURATION"``, each sleep stalls with probability P for a
  further DURATION s (a preempted or paged-out process), which the loop
  crosses under the held command as it would on the machine.

Such a run depends on the host's load through the loop's own work. With
``tick`` set, the host's clock is not read at all: each reading of the clock
advances simulated time by ``tick`` s, so the loop's work takes a fixed
time and a rehearsal is reproducible bit for bit, whatever else the machine
is doing (what the tests that fit models to rehearsal logs use)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..config.coerce import seed_of
from ..errors import ConfigError

__all__ = ["SimulatedClock", "parse_latency", "parse_stalls", "MAX_LATENCY_S", "MAX_STALL_S", "MAX_TICK_S"]

_LATENCY_KINDS = ("exponential", "uniform")


#: The largest injected wake-up latency (the mean of "exponential", the
#: maximum of "uniform"), s: a later wake-up is a stall, not jitter.
MAX_LATENCY_S = 1.0
#: The longest injected stall, s: ten times the longest watchdog
#: (heli.hardware.base.MAX_WATCHDOG_S), past which a stall only repeats the
#: watchdog's expiry, at the cost of simulating it.
MAX_STALL_S = 10.0
#: The largest ``tick``, s: a clock reading that costs more than a millisecond
#: would eat the period of any rate heli runs at.
MAX_TICK_S = 1e-3


def _number(name: str, text: str, value: str, upper: float = math.inf) -> float:
    try:
        v = float(value)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and 0 <= v <= upper):
        bound = f" and <= {upper:g}" if math.isfinite(upper) else ""
        raise ConfigError(name, text, f"{name} {text!r}: {value!r} must be a number >= 0{bound}")
    return v


def parse_latency(text: str | None) -> tuple[str, float] | None:
    """``"exponential:MEAN"`` or ``"uniform:MAX"`` (seconds) as (kind, value)."""
    if text is None:
        return None
    kind, _, value = text.partition(":")
    if kind not in _LATENCY_KINDS or not value:
        raise ConfigError("jitter", text, f"jitter {text!r} must be 'exponential:MEAN_S' or 'uniform:MAX_S'")
    return kind, _number("jitter", text, value, MAX_LATENCY_S)


def parse_stalls(text: str | None) -> tuple[float, float] | None:
    """``"P:DURATION"`` as (probability per sleep, duration in s)."""
    if text is None:
        return None
    p, _, d = text.partition(":")
    prob = _number("stalls", text, p, 1.0)
    duration = _number("stalls", text, d, MAX_STALL_S) if d else math.nan
    if not (prob <= 1 and math.isfinite(duration)):
        raise ConfigError("stalls", text, f"stalls {text!r} must be 'P:DURATION_S' with P in [0, 1]")
    return prob, duration


@dataclass
class SimulatedClock:
    """The clock and sleep of a rehearsal (module docstring). ``now`` is
    monotonic; ``slept`` is the simulated time the sleeps added."""

    latency: tuple[str, float] | None = None
    stalls: tuple[float, float] | None = None
    seed: int = 0
    #: None: the loop's work takes its real time (the host's perf_counter);
    #: a number of seconds: each reading of the clock advances it by that much
    #: and the host's clock is never read (a reproducible rehearsal).
    tick: float | None = None

    def __post_init__(self) -> None:
        if self.latency is not None:
            kind, v = self.latency
            parse_latency(f"{kind}:{v!r}")  # the same bounds as the text form
        if self.stalls is not None:
            parse_stalls(f"{self.stalls[0]!r}:{self.stalls[1]!r}")
        if self.tick is not None and (isinstance(self.tick, bool) or not isinstance(self.tick, (int, float))
                                      or not 0 < self.tick <= MAX_TICK_S):
            raise ConfigError("tick", self.tick, f"tick {self.tick!r} must be a number of seconds in "
                                                 f"(0, {MAX_TICK_S:g}]")
        self._rng = np.random.default_rng(seed_of("seed", self.seed))
        self.slept = 0.0
        self.stall_count = 0
        self._ticks = 0

    def now(self) -> float:
        if self.tick is None:
            return time.perf_counter() + self.slept
        self._ticks += 1
        return self._ticks * self.tick + self.slept

    def sleep(self, seconds: float) -> None:
        """Skip ``seconds`` (and the injected lateness) of simulated time."""
        if not seconds > 0:
            return
        late = 0.0
        if self.latency is not None:
            kind, v = self.latency
            late = self._rng.exponential(v) if kind == "exponential" else self._rng.uniform(0.0, v)
        if self.stalls is not None and self._rng.random() < self.stalls[0]:
            late += self.stalls[1]
            self.stall_count += 1
        self.slept += seconds + late

    def describe(self) -> dict:
        """What the log's header records."""
        return {"kind": "simulated", "latency": self.latency, "stalls": self.stalls, "seed": self.seed,
                "tick": self.tick,
                "note": ("simulated time = host perf_counter + skipped sleeps; work takes its real time"
                         if self.tick is None else
                         "simulated time = tick per clock reading + skipped sleeps; reproducible")}
