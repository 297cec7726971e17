"""The memory a real-time run holds for its whole duration, and its budget.

Per period the loop keeps one timing row (start error, compute, work, overrun,
missed: 5 float32, 20 bytes) for the statistics of the end record; the rest
is bounded whatever the duration (the log's buffer holds ``flush_interval``
of rows; the virtual machine's history a fixed count; the log itself is on
disk). A duration whose rows exceed :data:`MEMORY_BUDGET` is refused before
anything is allocated or opened."""

from __future__ import annotations

from ..errors import ConfigError

__all__ = ["MEMORY_BUDGET", "BYTES_PER_PERIOD", "check_duration"]

#: The most a run's per-period buffers may take: 2 GiB, i.e. 107 million
#: periods (59 h at 500 Hz, 30 h at 1 kHz).
MEMORY_BUDGET = 2 * 1024**3
#: What the loop keeps per period (``timing`` in loop.py: 5 float32).
BYTES_PER_PERIOD = 5 * 4


def check_duration(duration: float, rate_hz: float) -> None:
    """ConfigError (field "duration") if ``duration`` s at ``rate_hz`` needs
    more than :data:`MEMORY_BUDGET`; both are finite and > 0 here."""
    need = max(1.0, duration * rate_hz) * BYTES_PER_PERIOD
    if need > MEMORY_BUDGET:
        longest = MEMORY_BUDGET / BYTES_PER_PERIOD / rate_hz
        raise ConfigError("duration", duration,
                          f"duration {duration:g} s at {rate_hz:g} Hz needs {need / 2**30:.3g} GiB "
                          f"of run buffers, over the budget of {MEMORY_BUDGET / 2**30:g} GiB "
                          f"(heli.realtime.budget.MEMORY_BUDGET): at most {longest:.6g} s at this rate")
