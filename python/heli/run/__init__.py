"""Running a scenario: :func:`simulate` in the core, its :class:`Result`
(arrays, metrics, files, plots) and the diagnostics that warn when a run
says less than it seems to."""

from .result import Result, load_result
from .simulate import open_loop, simulate, simulator

__all__ = ["simulate", "simulator", "open_loop", "Result", "load_result"]
