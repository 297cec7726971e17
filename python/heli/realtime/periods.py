"""One run of the real-time loop, period by period (:mod:`heli.realtime.loop`
says what each period does, steps 1-5): its start (the pacer, the log), its
periods with the gap crossing under a held command, its guards and its safe
stop, with the state they share. :func:`heli.realtime.run` checks the
arguments and builds the controller; :class:`Loop` runs it."""

from __future__ import annotations

import gc
import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Scenario
from ..errors import DivergedError, SafeStopError
from ..hardware.base import LED_RUNNING, Backend
from .log import LogWriter
from .metrics import timing_stats
from .pacing import HardwarePacer, SoftwarePacer
from .report import RunReport, Status
from .safety import (
    OverrunBudget, SafetyError, SafetyLimits, StopRecord, StopSignals, guard_command, guard_reading,
    safe_stop,
)
from .simclock import SimulatedClock

__all__ = ["Loop", "LoopOptions", "GAP", "TRUTH_SOURCE"]

logger = logging.getLogger("heli.realtime.loop")  # the loop's one logger, as before the split

#: A gap between samples longer than this many periods is crossed in
#: sub-steps (``substep_gaps``).
GAP = 1.5
#: The healthy measurement that stands in for the truth (metadata text).
TRUTH_SOURCE = ("healthy measurement (theta, psi, theta_dot, psi_dot) before software fault "
                "injection, standing in for the true state as in the paper's experiment")


@dataclass(frozen=True)
class LoopOptions:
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


class Loop:
    """One run of :func:`run`: its start, its periods (module docstring, steps
    1-5) and its safe stop, with the state they share."""

    def __init__(self, scenario: Scenario, backend: Backend, ctl: Any, options: LoopOptions) -> None:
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
                      "options": self.scenario.oracle_signals},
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
