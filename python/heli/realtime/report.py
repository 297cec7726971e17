"""What a run of the real-time loop reports: a live :class:`Status` for a
status line, and the :class:`RunReport` of how it ended."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple

__all__ = ["Status", "RunReport"]


class Status(NamedTuple):
    """A live snapshot for a status line: tracking error x1 - x_d (rad)."""

    t: float
    error_theta: float
    error_psi: float
    lambda_hat: float
    u1: float
    u2: float
    overruns: int


@dataclass(frozen=True)
class RunReport:
    """How a run ended. ``reason``: "completed" (duration reached),
    "interrupted" (SIGINT / Ctrl-C) or "terminated" (SIGTERM); errors are
    raised instead, after the safe stop. ``timing``: see
    :func:`heli.realtime.metrics.timing_stats`."""

    reason: str
    periods: int
    t_last: float
    timing: dict[str, Any]
    log_path: str | None
    truth_source: str | None
    final_state: dict[str, Any] = field(default_factory=dict)
    shutdown_errors: tuple[str, ...] = ()
    #: What the safe stop did (:class:`heli.realtime.safety.StopRecord`).
    stop: dict[str, Any] = field(default_factory=dict)
