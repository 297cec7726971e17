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
"""

from __future__ import annotations

import contextlib
import gc
import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..config import Scenario
from ..run.diagnostics import warn_if_fault_never_happens
from ..errors import ConfigError, DivergedError, SafeStopError
from ..hardware.base import LED_RUNNING, Backend, check_rate
from .budget import check_duration
from .log import LogWriter
from .metrics import timing_stats
from .pacing import SPIN_S, HardwarePacer, SoftwarePacer, fifo_scheduling
from .safety import (
    OverrunBudget, SafetyError, SafetyLimits, StopRecord, StopSignals, guard_command, guard_reading,
    safe_stop,
)
from .simclock import SimulatedClock

__all__ = ["run", "RunReport", "Status", "oracle_signals"]

logger = logging.getLogger(__name__)

#: A gap between samples longer than this many periods is crossed in
#: sub-steps (``substep_gaps``).
GAP = 1.5
#: The highest loop rate, Hz: a period of 500 us is three times the p99 work
#: of a period measured on the development machine (docs/realtime.md, "Timing
#: on this machine": 68-169 us). Faster, the loop cannot hold its deadlines.
MAX_RATE_HZ = 2000.0
#: The healthy measurement that stands in for the truth (metadata text).
TRUTH_SOURCE = ("healthy measurement (theta, psi, theta_dot, psi_dot) before software fault "
                "injection, standing in for the true state as in the paper's experiment")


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
    opened once every start-up check has passed; an existing file is a
    FileError unless ``overwrite_log``. A duration whose per-period buffers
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
    warn_if_fault_never_happens(scenario, scenario.name or "run", duration)
    logger.info("run %s on %s: %g s at %g Hz, log %s", scenario.name or "scenario",
                type(backend).__name__, duration, rate_hz, log_path)
    ctl = heli.controller(at_rate if scenario.controller.kind in ("ftc", "ftlqr") else scenario)
    options = _Options(duration, rate_hz, log_path, limits,
                       inject_dead_zone, spin_s, status, status_interval, handle_signals,
                       realtime_priority, substep_gaps, overwrite_log, clock)
    scope = contextlib.ExitStack()
    if realtime_priority is not None:
        scope.enter_context(fifo_scheduling(realtime_priority))
    with scope:
        return _Loop(scenario, backend, ctl, options).run()


@dataclass(frozen=True)
class _Options:
    """The arguments of :func:`run`, checked (its docstring says what each does)."""

    duration: float
    rate_hz: float
    log_path: str | os.PathLike | None
    limits: SafetyLimits
    inject_dead_zone: bool
    spin_s: float
    status: Callable[[Status], None] | None
    status_interval: float
    handle_signals: bool
    realtime_priority: int | None
    substep_gaps: bool
    overwrite_log: bool
    sim_clock: SimulatedClock | None


class _Loop:
    """One run of :func:`run`: its start, its periods (module docstring, steps
    1-5) and its safe stop, with the state they share."""

    def __init__(self, scenario: Scenario, backend: Backend, ctl: Any, options: _Options) -> None:
        self.scenario, self.backend, self.ctl, self.o = scenario, backend, ctl, options
        self.needs_truth = ctl.needs_truth
        self.truth_source = TRUTH_SOURCE if self.needs_truth else None
        self.n_total = max(1, round(options.duration * options.rate_hz))
        self.period = 1.0 / options.rate_hz
        # O(sat(u)) of (8), the core's actuator, when the loop injects it in software
        self.inject = ctl.actuate if options.inject_dead_zone else None
        self.clock = time.perf_counter if options.sim_clock is None else options.sim_clock.now
        self.pacer = self._pacer()
        # start_error, compute, work, overrun, missed per period: float32 keeps a
        # long run's in-memory timing small (20 B/period) at 0.1 us resolution
        self.timing = np.zeros((self.n_total, 5), dtype=np.float32)
        self.i, self.t, self.overruns = 0, 0.0, 0
        self.budget = OverrunBudget(options.limits, options.rate_hz)
        self.reason = "completed"
        self.error: BaseException | None = None
        self.t_diverged: float | None = None
        self.t_first: float | None = None
        self.t_prev: float | None = None
        self.reading_prev: tuple[float, ...] | None = None
        self.next_status = 0.0
        self.u_last = (0.0, 0.0)  # the controller's last command, which the plant holds
        self.log: LogWriter | None = None
        self.stats: dict[str, Any] = {}
        self.final: dict[str, Any] = {}

    def _pacer(self) -> HardwarePacer | SoftwarePacer:
        """The backend's clock if it has one, else software deadlines."""
        o = self.o
        if self.backend.has_hardware_clock:
            return HardwarePacer(o.rate_hz, clock=self.clock)
        if o.sim_clock is None:
            return SoftwarePacer(o.rate_hz, o.spin_s)
        # no spinning: a skipped sleep lands past its deadline
        return SoftwarePacer(o.rate_hz, 0.0, clock=o.sim_clock.now, sleep=o.sim_clock.sleep)

    def _open_log(self) -> LogWriter | None:
        """The log, its header saying how the run is made (docs/realtime.md)."""
        import heli

        o, backend = self.o, self.backend
        return None if o.log_path is None else LogWriter(o.log_path, {
            "format": "heli-log", "version": 1, "heli_version": heli.__version__,
            "started_unix": time.time(), "scenario": self.scenario.to_dict(), "rate_hz": o.rate_hz,
            "duration": o.duration, "backend": backend.describe(),
            "pacing": "hardware clock" if backend.has_hardware_clock else "software deadlines",
            "truth": {"needed": self.needs_truth, "source": self.truth_source,
                      "options": oracle_signals(self.scenario)},
            "fault_injection": "software: y_f = lam * y for t > Tf (18)",
            "dead_zone_injection": self.inject is not None, "safety": o.limits.to_dict(),
            "realtime_priority": o.realtime_priority, "substep_gaps": o.substep_gaps,
            "clock": {"kind": "host"} if o.sim_clock is None else o.sim_clock.describe(),
        }, o.rate_hz, overwrite=o.overwrite_log)

    def run(self) -> RunReport:
        """The run from its start to its safe stop, whatever ends it."""
        self.log = self._open_log()
        gc_was_enabled = gc.isenabled()
        with StopSignals(self.o.handle_signals) as stop:
            try:
                self._periods(stop)
            except BaseException as e:  # noqa: BLE001 - re-raised after the safe stop
                self._failed(e, stop)
            finally:
                stop.shutting_down = True
                if gc_was_enabled:
                    gc.enable()
                stopped = self._safe_stop(stop)
        return self._report(stopped)

    def _periods(self, stop: StopSignals) -> None:
        """Start the machine, then period after period until the end or a stop signal."""
        backend = self.backend
        backend.open(self.o.rate_hz, self.o.limits.watchdog_s)
        backend.write(0.0, 0.0)
        backend.enable(True)
        backend.led(*LED_RUNNING)
        gc.disable()  # no collector pauses inside the loop; it allocates no cycles
        self.pacer.begin()
        while True:
            self.pacer.wait(lambda: stop.requested)
            r = backend.read()
            k, start_error, missed = self.pacer.started(r.t, self.clock())
            if stop.requested or k >= self.n_total:
                break
            self._period(r, start_error, missed)
        if stop.requested:
            self.reason = stop.reason

    def _period(self, r: Any, start_error: float, missed: int) -> None:
        """One period on the reading ``r`` (module docstring, steps 1-5)."""
        if self.t_first is None:
            self.t_first = r.t
        t = self.t = r.t - self.t_first
        guard_reading(r, self.o.limits, t)
        g1, g2 = self.ctl.fault_gain(t)  # (18), the core's rule t > Tf
        y_f = (g1 * r.theta, g2 * r.psi)
        truth = (r.theta, r.psi, r.theta_dot, r.psi_dot) if self.needs_truth else None
        c0 = self.clock()
        reading = (r.theta, r.psi, r.theta_dot, r.psi_dot)
        u = self._control(t, y_f, truth, reading, r.rotor_speeds)
        compute = self.clock() - c0
        self.t_prev, self.reading_prev, self.u_last = t, reading, u
        guard_command(u[0], u[1], t)
        self._check_divergence(t, reading, u)
        v = self._write(u)
        work = self.clock() - self.pacer.start
        overran = self.pacer.finished(self.clock())
        self.overruns += overran
        self.timing[self.i] = (start_error, compute, work, overran, missed)
        self.i += 1
        self._record(r, t, y_f, u, v, (start_error, compute, work, float(overran), float(missed)))
        self.budget.add(overran, t)

    def _control(self, t: float, y_f: tuple[float, float], truth: tuple[float, ...] | None,
                 reading: tuple[float, ...], speeds: tuple[float, float]) -> tuple[float, float]:
        """The controller's command at t (step 3; the rotor speeds for the
        lag-aware controllers), a stall's gap crossed first."""
        try:
            if self.o.substep_gaps and self.t_prev is not None and t - self.t_prev > GAP * self.period:
                self._cross_gap(t, reading, speeds)
            u1, u2 = self.ctl.step(t, y_f, truth, rotor_speeds=speeds)
        except DivergedError:
            self.t_diverged = t
            raise
        return u1, u2

    def _cross_gap(self, t: float, reading: tuple[float, ...], speeds: tuple[float, float]) -> None:
        """A stall: cross the gap in steps of about one period, not in one
        forward-Euler step the observer cannot take, on the reading
        interpolated linearly from the last one (a held reading would be a
        step in y, which the measured form's estimator differentiates) and
        under the command the plant actually kept (hold=)."""
        t_prev, ctl = self.t_prev, self.ctl
        assert t_prev is not None and self.reading_prev is not None
        n = math.ceil((t - t_prev) / self.period)
        for j in range(1, n):
            w = j / n
            tj = t_prev + w * (t - t_prev)
            rj = [a + w * (b - a) for a, b in zip(self.reading_prev, reading)]
            gj = ctl.fault_gain(tj)
            ctl.step(tj, (gj[0] * rj[0], gj[1] * rj[1]), tuple(rj) if self.needs_truth else None,
                     hold=self.u_last, rotor_speeds=speeds)

    def _check_divergence(self, t: float, reading: tuple[float, ...], u: tuple[float, float]) -> None:
        """The simulator's divergence bounds (docs/model.md): SafetyError if one is broken."""
        broken = self.ctl.divergence(t, reading, u)
        if broken is not None:
            self.t_diverged = t
            raise SafetyError(broken[0], broken[1], (
                f"diverged at t = {t:.4f} s: {broken[0]}: {broken[1]:.4g} > {broken[2]:.4g}"))

    def _write(self, u: tuple[float, float]) -> tuple[float, float]:
        """Steps 4-5: v = O(sat(u)) if injected, clamped to the voltage limit, written."""
        vmax1, vmax2 = self.o.limits.voltage_limit
        v1, v2 = self.inject(u) if self.inject else u
        v1 = vmax1 if v1 > vmax1 else (-vmax1 if v1 < -vmax1 else v1)
        v2 = vmax2 if v2 > vmax2 else (-vmax2 if v2 < -vmax2 else v2)
        self.backend.write(v1, v2)
        return v1, v2

    def _record(self, r: Any, t: float, y_f: tuple[float, float], u: tuple[float, float],
                v: tuple[float, float], timing: tuple[float, ...]) -> None:
        """The period's log row and, when due, the status line."""
        s = self.ctl.state()
        xh, lh = s["x_hat"], s["lambda_hat"]
        xd1, xd2 = self.ctl.reference(t)
        if self.log is not None:
            self.log.append((t, r.theta, r.psi, r.theta_dot, r.psi_dot, y_f[0], y_f[1],
                             xh[0], xh[1], xh[2], xh[3], xd1, xd2, u[0], u[1], v[0], v[1], lh,
                             s["zeta_hat"], r.currents[0], r.currents[1], r.rotor_speeds[0],
                             r.rotor_speeds[1], *timing))
        if self.o.status is not None and t >= self.next_status:
            self.next_status = t + self.o.status_interval
            self.o.status(Status(t, r.theta - xd1, r.psi - xd2, lh, v[0], v[1], self.overruns))

    def _failed(self, e: BaseException, stop: StopSignals) -> None:
        """What ended the run, from the exception that left the loop."""
        self.error = e
        if stop.requested and isinstance(e, KeyboardInterrupt):
            self.reason, self.error = stop.reason, None  # a second signal broke a blocked call
        elif isinstance(e, KeyboardInterrupt):
            self.reason = "interrupted"  # no handler installed: re-raised below
        else:
            self.reason = "diverged" if isinstance(e, DivergedError) or self.t_diverged is not None else "error"

    def _safe_stop(self, stop: StopSignals) -> StopRecord:
        """0 V, motors off, the watchdog stopped only once that is confirmed
        (:func:`heli.realtime.safety.safe_stop`); the log closed with its end
        record whatever the stop did."""
        stopped = StopRecord(errors=["the safe stop did not run to its end"])
        try:
            stopped = safe_stop(self.backend)
        finally:
            start_error, compute, work, overrun, missed = self.timing[:self.i].T
            self.stats = timing_stats(start_error, compute, work, overrun, missed, self.o.rate_hz)
            self.final = self.ctl.state()
            if self.log is not None:
                error = self.error
                self.log.close({"reason": self.reason, "t_diverged": self.t_diverged, "periods": self.i,
                                "t_last": self.t,
                                "error": None if error is None else f"{type(error).__name__}: {error}",
                                "timing": self.stats, "final_state": self.final, "stop": stopped.to_dict(),
                                "shutdown_errors": stopped.errors, "signal": stop.signum})
                if self.log.failure is not None and self.error is None:  # close never raises
                    self.error, self.reason = self.log.failure, "error"
        return stopped

    def _report(self, stopped: StopRecord) -> RunReport:
        """The run's report, or its error raised (SafeStopError first)."""
        error, i, t = self.error, self.i, self.t
        if stopped.errors:
            what = "the run ended" if error is None else f"the run stopped ({type(error).__name__}: {error})"
            cut = ("the watchdog's expiry cut the outputs" if stopped.watchdog == "expired" else
                   "the outputs may still be live: switch the amplifier off")
            raise SafeStopError(f"{what} but the safe stop failed ({'; '.join(stopped.errors)}); {cut}",
                                stopped, error) from error
        logger.info("run ended (%s) after %d periods, t = %.4g s; %d overruns", self.reason, i, t,
                    self.overruns)
        if stopped.interrupt is not None:
            raise stopped.interrupt
        if error is not None:
            raise error
        return RunReport(reason=self.reason, periods=i, t_last=t, timing=self.stats,
                         log_path=None if self.log is None else self.log.path,
                         truth_source=self.truth_source, final_state=self.final,
                         shutdown_errors=tuple(stopped.errors), stop=stopped.to_dict())
