"""The real-time loop on a Quanser Aero 2 or the virtual one
(``docs/realtime.md``): :func:`run`, its safety layer, the crash-safe log and
:func:`load_log`.

``import heli`` does not import this package."""

from __future__ import annotations

from .export import export_log
from .log import RealtimeResult, load_log, read_log
from .loop import RunReport, Status, oracle_signals, run
from .metrics import run_metrics, timing_stats
from .safety import SafetyError, SafetyLimits

__all__ = [
    "run", "RunReport", "Status", "SafetyLimits", "SafetyError",
    "load_log", "read_log", "RealtimeResult", "run_metrics", "timing_stats", "oracle_signals",
    "export_log",
]
