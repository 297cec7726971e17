"""The real-time loop: every period, read -> software fault injection ->
controller step (Rust) -> optional software dead zone -> voltage clamp ->
write, with the safety layer around it and every sample streamed to the log.

Per period k (t is the sample time, relative to the first sample):

1. ``r = backend.read()`` (blocks until the sample with a hardware clock;
   else the pacer has slept to the deadline first); guards: finite, envelope.
2. ``y_f = lam(t) y`` with ``lam(t) = 1`` for t <= Tf and ``fault.lam`` after,
   the sensor fault (18) injected in software on the healthy encoders, as the
   paper's experiment does.
3. ``u = controller.step(t, y_f, truth, rotor_speeds=r.rotor_speeds)`` (the
   tachometers, which the lag-aware controllers read); where the scenario asks for oracle
   signals (``controller.needs_truth``) the healthy measurement
   ``(theta, psi, theta_dot, psi_dot)`` stands in for the true state, as in the
   paper's experiment; the log's metadata says so. Guard: u finite.
4. optionally ``v = O(sat(u))``, the scenario's saturation and dead zone (8)
   injected in software; else ``v = u``.
5. ``v`` clamped to ``safety.voltage_limit`` (never above the 24 V amplifier
   limit), written; the watchdog is fed by the read. Before the write, the
   reading and u are checked against the scenario's divergence bounds and
   physical envelope (``[simulation]``, as in a simulation): a run that
   breaks one stops (``reason = "diverged"``).

:func:`run` checks its arguments and builds the controller; the run itself,
period by period, is :class:`heli.realtime.periods.Loop`'s, and what it
reports is :mod:`heli.realtime.report`'s.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
from collections.abc import Callable

from ..config import Scenario
from ..errors import ConfigError
from ..hardware.base import Backend, check_rate
from ..run.diagnostics import warn_if_fault_never_happens
from .budget import check_duration
from .pacing import SPIN_S, fifo_scheduling
from .periods import Loop, LoopOptions
from .report import RunReport, Status
from .safety import SafetyLimits
from .simclock import SimulatedClock

__all__ = ["run", "RunReport", "Status", "oracle_signals"]

logger = logging.getLogger(__name__)

#: The highest loop rate, Hz: a period of 500 us is three times the p99 work
#: of a period measured on the development machine (docs/realtime.md, "Timing
#: on this machine": 68-169 us). Faster, the loop cannot hold its deadlines.
MAX_RATE_HZ = 2000.0


def oracle_signals(scenario: Scenario) -> list[str]:
    """The scenario options that select a signal no sensor gives: an alias of
    :attr:`heli.Scenario.oracle_signals` (the core's list), kept for the
    ``heli.realtime`` API.

    Parameters
    ----------
    scenario : Scenario
        The scenario to run on a machine.

    Returns
    -------
    list of str
        Dotted options (``"controller.z1"``); empty in measured form.
    """
    return scenario.oracle_signals


def _check(name: str, v: float) -> float:
    if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
        raise ConfigError(name, v, f"{name} must be a finite number > 0, got {v!r}")
    return float(v)


def _check_rates(backend: Backend, duration: float, rate_hz: float, status_interval: float,
                 clock: SimulatedClock | None) -> tuple[float, float]:
    """``duration`` and ``rate_hz`` as checked floats; ConfigError for a bad
    one, a too fast rate, a simulated clock on a hardware clock or a duration
    over the memory budget."""
    duration, rate_hz = _check("duration", duration), _check("rate_hz", rate_hz)
    if rate_hz > MAX_RATE_HZ:
        raise ConfigError("rate_hz", rate_hz, f"rate_hz must be <= {MAX_RATE_HZ:g} Hz (the fastest rate the "
                          f"loop holds, docs/realtime.md), got {rate_hz:g}")
    _check("status_interval", status_interval)
    if clock is not None and backend.has_hardware_clock:
        raise ConfigError("clock", "simulated", "a simulated clock needs a backend without a hardware "
                          f"clock (the virtual Aero 2), not {backend.name!r}")
    check_duration(duration, rate_hz)
    return duration, rate_hz


def run(scenario: Scenario, backend: Backend, duration: float, rate_hz: float,
        log_path: str | os.PathLike | None = None, *, safety: SafetyLimits | None = None,
        inject_dead_zone: bool = False, spin_s: float = SPIN_S,
        status: Callable[[Status], None] | None = None, status_interval: float = 0.25,
        handle_signals: bool = True, realtime_priority: int | None = None,
        substep_gaps: bool = True, overwrite_log: bool = False,
        clock: SimulatedClock | None = None) -> RunReport:
    """Run the scenario's controller on ``backend`` for ``duration`` s at
    ``rate_hz`` (module docstring). Every exit (the end, an exception anywhere,
    Ctrl-C, SIGTERM) writes 0 V, disables the motors, sets the LED red, closes
    the backend and closes the log, whose end record says what the stop wrote
    and whether each write succeeded (``stop``). If 0 V or the disable cannot
    be confirmed, the watchdog is not stopped but left to cut the outputs, and
    :class:`~heli.errors.SafeStopError` is raised. Ctrl-C and SIGTERM end the
    run like the end of ``duration`` (``RunReport.reason`` says which); any
    error is re-raised after the safe stop. ``status`` is called every
    ``status_interval`` s of run time. Signals are handled only from the main
    thread (``handle_signals``). ``realtime_priority`` (1-99, Linux) runs the
    loop under SCHED_FIFO (:func:`heli.realtime.pacing.fifo_scheduling`).
    ``substep_gaps``: after a stall (more than 1.5 periods since the previous
    sample) the controller is stepped across the gap at about one period per
    step on the reading interpolated linearly from the previous one and under
    the command the plant kept (``Controller.step(..., hold=)``), only the
    last command being written; one
    forward-Euler step over a long gap is unstable for the observer gains of
    the paper (P11 = 450 needs steps under 2 / 450 s = 4.4 ms). The log is
    opened once every start-up check (the backend's dependencies too) has
    passed; an existing file is a FileError unless ``overwrite_log``. A duration whose per-period buffers
    exceed :data:`heli.realtime.budget.MEMORY_BUDGET` is a ConfigError.
    ``clock``: a :class:`~heli.realtime.simclock.SimulatedClock` for a
    rehearsal faster than real time (the backend must read the same clock);
    the loop paces on it and its sleeps are skipped.

    Parameters
    ----------
    scenario : Scenario
        Its controller runs, sampled at ``rate_hz``.
    backend : Backend
        The machine: :class:`heli.hardware.QuanserAero2`, or the twin
        :class:`heli.hardware.VirtualAero2`.
    duration : float
        Run time, s.
    rate_hz : float
        Control rate, Hz.
    log_path : str or os.PathLike, optional
        The log to write (``.helilog``, :func:`heli.load_log` reads it).
    safety : SafetyLimits, optional
        The safety layer's limits; by default
        :meth:`SafetyLimits.for_scenario`.
    inject_dead_zone : bool, optional
        Pass the command through the scenario's saturation and dead zone
        (8) in software before it is written.
    spin_s : float, optional
        How long before each deadline the loop stops sleeping and spins, s.
    status : callable, optional
        Called with a :class:`Status` every ``status_interval`` s.
    status_interval : float, optional
        s of run time between ``status`` calls.
    handle_signals : bool, optional
        End on Ctrl-C and SIGTERM with a safe stop (main thread only).
    realtime_priority : int, optional
        SCHED_FIFO priority, 1-99 (Linux).
    substep_gaps : bool, optional
        Step the controller across a stall (above).
    overwrite_log : bool, optional
        Replace an existing ``log_path``.
    clock : SimulatedClock, optional
        A simulated clock for a rehearsal (above).

    Returns
    -------
    RunReport
        How the run ended, its timing, the log's path and the final state.

    Raises
    ------
    SafeStopError
        0 V or the disable could not be confirmed.
    ConfigError
        A rate, duration or setting out of range.
    FileError
        ``log_path`` exists and ``overwrite_log`` is False.
    HardwareError
        The backend failed (re-raised after the safe stop).
    """
    import heli

    duration, rate_hz = _check_rates(backend, duration, rate_hz, status_interval, clock)
    # The core checks the estimator against the simulation's step; here the
    # step is the loop's period (the rule of config.rs, sampled mode).
    # A lag-aware controller is a sampled design, one period per step: it is
    # built at the loop's rate (an LQ servo designed for another is an error).
    period = 1.0 / rate_hz
    at_rate = scenario.with_({"simulation.mode": "sampled", "simulation.sample_rate": rate_hz,
                              "simulation.dt": period, "simulation.record_dt": period,
                              "simulation.t_end": period})
    limits = safety or SafetyLimits.for_scenario(scenario)
    check_rate(rate_hz, limits.watchdog_s)  # the physical bounds, before the log or the machine
    backend.check_dependencies()  # Quanser's library
    warn_if_fault_never_happens(scenario, scenario.name or "run", duration)
    logger.info("run %s on %s: %g s at %g Hz, log %s", scenario.name or "scenario",
                type(backend).__name__, duration, rate_hz, log_path)
    ctl = heli.controller(at_rate if scenario.controller.kind in ("ftc", "ftlqr") else scenario)
    options = LoopOptions(duration, rate_hz, log_path, limits,
                       inject_dead_zone, spin_s, status, status_interval, handle_signals,
                       realtime_priority, substep_gaps, overwrite_log, clock)
    scope = contextlib.ExitStack()
    if realtime_priority is not None:
        scope.enter_context(fifo_scheduling(realtime_priority))
    with scope:
        return Loop(scenario, backend, ctl, options).run()


