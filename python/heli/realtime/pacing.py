"""Pacing the loop: by the backend's hardware clock when it has one, else by
absolute deadlines t0 + k T (sleep, then spin for the last stretch).

Both pacers give, per period, its index k, its start-time error and how many
periods were skipped before it, and say at its end whether it overran (its
work finished after the next period should have started). Absolute deadlines
do not drift: a late period does not shift the ones after it. A period late
by more than a whole period skips the deadlines already past, so the loop
never runs a burst of catch-up periods."""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Callable, Iterator

from ..errors import ConfigError
from ..hardware.base import STOP_LATENCY_S

__all__ = ["SoftwarePacer", "HardwarePacer", "SPIN_S", "fifo_scheduling"]

#: Default busy-wait stretch before each deadline, s. time.sleep overshoots
#: by ~0.1 ms typically on Linux (timer slack, wake-up latency), with a long
#: tail; spinning the last 0.3 ms absorbs the typical case.
SPIN_S = 3e-4


class SoftwarePacer:
    """Absolute deadlines ``t0 + k / rate_hz`` on ``clock``."""

    hardware = False

    def __init__(self, rate_hz: float, spin_s: float = SPIN_S,
                 clock: Callable[[], float] = time.perf_counter,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.period = 1.0 / rate_hz
        self.spin_s = spin_s
        self._clock, self._sleep = clock, sleep
        self._t0 = 0.0
        self._k = 0
        self._wake = 0.0
        self._skipped = 0

    def begin(self) -> None:
        """The first deadline is now."""
        self._t0 = self._clock()
        self._k = 0
        self._skipped = 0

    def wait(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Return at the current period's deadline (sleep, then spin), or
        sooner once ``stop()`` is true: the sleep is cut in slices of at most
        :data:`~heli.hardware.base.STOP_LATENCY_S`, and a signal whose handler
        returns does not cut a ``time.sleep`` short (PEP 475)."""
        clock = self._clock
        deadline = self._t0 + self._k * self.period
        while (remaining := deadline - clock()) > self.spin_s:
            if stop():
                break
            self._sleep(min(remaining - self.spin_s, STOP_LATENCY_S))
        while clock() < deadline and not stop():
            pass
        self._wake = clock()

    def started(self, t_sample: float, now: float) -> tuple[int, float, int]:
        """(k, start-time error, periods skipped before this one); the start is
        when ``wait`` returned."""
        skipped, self._skipped = self._skipped, 0
        return self._k, self._wake - (self._t0 + self._k * self.period), skipped

    @property
    def start(self) -> float:
        return self._wake

    def finished(self, now: float) -> bool:
        """End of the period's work at ``now``: True if it overran. The next
        period is the next deadline, or, if more than one period late, the
        latest deadline already past (the ones between are skipped)."""
        nxt = self._k + 1
        overran = now > self._t0 + nxt * self.period
        if overran:
            latest = math.floor((now - self._t0) / self.period)
            if latest > nxt:
                self._skipped = latest - nxt
                nxt = latest
        self._k = nxt
        return overran


class HardwarePacer:
    """The backend's reads block until each hardware-timed sample; the sample
    index is ``round(t_sample * rate_hz)``. Start-time errors are measured on
    the host clock against the first sample's arrival plus k periods."""

    hardware = True

    def __init__(self, rate_hz: float, clock: Callable[[], float] = time.perf_counter) -> None:
        self.period = 1.0 / rate_hz
        self.rate = rate_hz
        self._clock = clock
        self._anchor: float | None = None
        self._k = -1
        self._start = 0.0

    def begin(self) -> None:
        self._anchor, self._k = None, -1

    def wait(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Nothing to do: the read blocks (for at most one period, which
        :data:`~heli.hardware.base.MIN_RATE_HZ` bounds by the stop latency)."""

    def started(self, t_sample: float, now: float) -> tuple[int, float, int]:
        k = round(t_sample * self.rate)
        if self._anchor is None:
            self._anchor = now - k * self.period
            skipped = 0
        else:
            skipped = max(k - self._k - 1, 0)
        self._k, self._start = k, now
        return k, now - (self._anchor + k * self.period), skipped

    @property
    def start(self) -> float:
        return self._start

    def finished(self, now: float) -> bool:
        if self._anchor is None:  # no sample yet
            return False
        return now > self._anchor + (self._k + 1) * self.period


@contextlib.contextmanager
def fifo_scheduling(priority: int) -> Iterator[None]:
    """Run the calling thread under Linux's SCHED_FIFO real-time policy at
    ``priority`` (1-99) inside the block, restoring its policy after. It keeps
    ordinary processes from preempting the loop; it needs root, CAP_SYS_NICE
    or an rtprio limit (/etc/security/limits.conf)."""
    setter = getattr(os, "sched_setscheduler", None)
    if setter is None:
        raise ConfigError("realtime_priority", priority, "realtime_priority needs Linux's SCHED_FIFO")
    low, high = os.sched_get_priority_min(os.SCHED_FIFO), os.sched_get_priority_max(os.SCHED_FIFO)
    if not (isinstance(priority, int) and low <= priority <= high):
        raise ConfigError("realtime_priority", priority,
                          f"realtime_priority must be an integer in {low}..{high}, got {priority!r}")
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        setter(0, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError as e:
        raise ConfigError("realtime_priority", priority, (
            f"realtime_priority = {priority} needs permission for SCHED_FIFO (root, CAP_SYS_NICE or "
            f"an rtprio limit): {e}")) from e
    try:
        yield
    finally:
        setter(0, policy, param)
