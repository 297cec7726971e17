"""The real-time loop on the virtual Aero 2: tracking under the Section V
settings at 500 Hz and 1 kHz in real time, every exit path (checked by the
last writes the backend received), signals and kill -9 in a subprocess, the
log format, the Python metrics against the core's, and ``heli run``.

Timing is printed, never asserted: nothing here fails because a machine is slow."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import heli
from heli.errors import ConfigError, DivergedError, HardwareError
from heli.hardware import LED_STOPPED, VirtualAero2
from heli.realtime import SafetyError, SafetyLimits, load_log, read_log, run, run_metrics
from heli.realtime.log import COLUMNS, FLUSH_INTERVAL, LogWriter
from heli.run.result import METRIC_NAMES

#: Section V settings (55 nodes, lam = 0.7, 24 V, Aero 2 plant), fault at 1 s.
SECTION_V = heli.preset("exp_b_proposed").with_({"fault.Tf": 1.0})
#: |x1 - x_d| bound over a whole run, rad. The sampled-mode simulation of the
#: same settings peaks at 0.057 rad (the fault transient) at 500 Hz and 1 kHz;
#: the bound leaves 2.5x for encoder quantisation, the clamp after the dead
#: zone, jitter and periods skipped on a loaded machine.
TRACKING_BOUND = 0.15
#: lambda_hat within 5 % of lambda 2 s after the fault (it settles within 2 %
#: in 0.41 s in simulation).
LAMBDA_BAND = 0.05
#: Run length of the exit-path tests, s.
SHORT = 0.3
#: Safety limits for tests not about timing: a loaded test machine can stall
#: the loop for longer than the default 0.1 s watchdog or keep it late for a
#: while; the watchdog and the overrun budget have tests of their own.
RELAXED = SafetyLimits.for_scenario(SECTION_V, watchdog_s=1.0, overrun_budget=None)


def assert_made_safe(b: VirtualAero2) -> None:
    assert b.last_write == (0.0, 0.0)
    assert b.last_enable is False
    assert b.last_led == LED_STOPPED
    assert b.events[-1][1] == "close"


@pytest.mark.parametrize("rate", [500.0, 1000.0])
def test_virtual_aero2_tracks_and_estimates_lambda_in_real_time(rate, tmp_path) -> None:
    b = VirtualAero2(SECTION_V, rate_noise=0.01, seed=1)
    report = run(SECTION_V, b, 3.0, rate, tmp_path / "run.helilog", safety=RELAXED)
    r = load_log(tmp_path / "run.helilog")
    print(f"\n{rate:g} Hz timing: {json.dumps(report.timing)}")
    assert report.reason == r.reason == "completed" and r.intact
    assert r.t[-1] > 2.5
    assert np.abs(r.tracking_error).max() < TRACKING_BOUND
    lam = SECTION_V.fault.lam[0]
    assert np.abs(r.lambda_hat[r.t <= 1.0] - 1.0).max() < 0.01  # healthy before the fault
    assert abs(r.lambda_hat[-1] - lam) < LAMBDA_BAND * lam
    # the fault is injected in software on the healthy measurement, exactly
    after = r.t > 1.0
    np.testing.assert_array_equal(r.y_f[after], lam * r.x[after, :2])
    np.testing.assert_array_equal(r.y_f[~after], r.x[~after, :2])
    assert np.abs(r.u_applied).max() <= 24.0
    assert r.meta["truth"]["needed"] and "healthy measurement" in r.meta["truth"]["source"]
    assert "observer.e_pos" in r.meta["truth"]["options"]
    assert isinstance(r, heli.Result) and set(METRIC_NAMES) <= set(r.metrics)
    assert r.metrics["lambda_hat_final"] == r.lambda_hat[-1]
    assert r.timing["periods"] == len(r.t) == report.periods
    assert_made_safe(b)
    if rate == 500.0:  # the figures of a simulation apply
        from heli.run.plotting import plot_result

        plot_result(r, tmp_path / "run.png")
        assert (tmp_path / "run.png").stat().st_size > 10_000


# -- exit paths ------------------------------------------------------------------------------

class Faulty(VirtualAero2):
    """Fails in ``where`` on the ``at``-th call."""

    def __init__(self, scenario, where: str, at: int = 20, **kw) -> None:
        super().__init__(scenario, **kw)
        self.where, self.at, self.reads, self.n_writes = where, at, 0, 0

    def open(self, rate_hz, watchdog_s):
        if self.where == "open":
            raise HardwareError("no such board")
        super().open(rate_hz, watchdog_s)

    def read(self):
        self.reads += 1
        if self.where == "read" and self.reads == self.at:
            raise RuntimeError("boom")
        r = super().read()
        if self.reads >= self.at:
            if self.where == "nan":
                return r._replace(theta_dot=math.nan)
            if self.where == "envelope":
                return r._replace(theta=1.2)
            if self.where == "slow":
                time.sleep(0.006)  # three periods at 500 Hz
        if self.where == "stall" and self.reads == self.at:
            time.sleep(0.1)
        return r

    def write(self, u1, u2):
        self.n_writes += 1
        if self.where == "write" and self.n_writes == self.at:
            raise HardwareError("USB unplugged")
        super().write(u1, u2)


class FakeController:
    """The real controller, failing at the 20th step."""

    def __init__(self, real, how: str) -> None:
        self.real, self.how, self.n = real, how, 0

    @property
    def needs_truth(self) -> bool:
        return self.real.needs_truth

    def step(self, t, y, truth=None, hold=None, rotor_speeds=None):
        self.n += 1
        if self.n >= 20:
            if self.how == "nan":
                return (math.nan, 0.0)
            raise DivergedError(f"the controller diverged at t = {t}")
        return self.real.step(t, y, truth, hold=hold, rotor_speeds=rotor_speeds)

    def __getattr__(self, name):  # the rest of the controller's interface
        return getattr(self.real, name)


@pytest.mark.parametrize(("where", "error", "match"), [
    ("read", RuntimeError, "boom"),
    ("write", HardwareError, "USB unplugged"),
    ("open", HardwareError, "no such board"),
    ("nan", SafetyError, "reading.theta_dot = nan"),
    ("envelope", SafetyError, "pitch left the envelope"),
    ("slow", SafetyError, "overrun budget exceeded"),
])
def test_every_failure_ends_with_the_machine_made_safe(where, error, match, tmp_path) -> None:
    b = Faulty(SECTION_V, where)
    safety = SafetyLimits.for_scenario(SECTION_V, watchdog_s=1.0, overrun_window=0.05,
                                       overrun_budget=0.5 if where == "slow" else None)
    with pytest.raises(error, match=match):
        run(SECTION_V, b, 5.0, 500.0, tmp_path / "x.helilog", safety=safety)
    r = load_log(tmp_path / "x.helilog")
    if where == "open":  # a board never opened drives nothing: nothing is written to it
        assert not b.writes and not b.enables and not b.leds and r.end["stop"]["watchdog"] == "not armed"
    else:
        assert_made_safe(b)
    assert r.reason == "error" and match in r.end["error"]
    if where in ("nan", "envelope"):
        assert r.t[-1] < 1.0


def test_normal_end_and_keyboard_interrupt_anywhere(tmp_path) -> None:
    b = VirtualAero2(SECTION_V)
    assert run(SECTION_V, b, SHORT, 500.0, safety=RELAXED).reason == "completed"
    assert_made_safe(b)

    def status(s):
        if s.t > 0.1:
            raise KeyboardInterrupt

    b = VirtualAero2(SECTION_V)
    with pytest.raises(KeyboardInterrupt):
        run(SECTION_V, b, 5.0, 500.0, tmp_path / "k.helilog", safety=RELAXED, status=status,
            status_interval=0.02)
    assert_made_safe(b)
    assert load_log(tmp_path / "k.helilog").reason == "interrupted"


@pytest.mark.parametrize("how", ["nan", "diverged"])
def test_controller_failures_end_safely(how, monkeypatch, tmp_path) -> None:
    real = heli.controller
    monkeypatch.setattr(heli, "controller", lambda s: FakeController(real(s), how))
    b = VirtualAero2(SECTION_V)
    with pytest.raises(SafetyError if how == "nan" else DivergedError):
        run(SECTION_V, b, 5.0, 500.0, tmp_path / "c.helilog", safety=RELAXED)
    assert_made_safe(b)
    r = load_log(tmp_path / "c.helilog")
    if how == "nan":
        assert "non-finite output" in r.end["error"] and r.reason == "error"
    else:  # a diverged run reads back like a diverged simulation
        assert r.reason == "diverged" and r.diverged and r.metrics["t_diverged"] > r.t[-1]
        assert all(r.metrics[name] is None for name in METRIC_NAMES)


def test_a_stall_is_crossed_in_substeps(tmp_path) -> None:
    b = Faulty(SECTION_V, "stall", at=150)
    run(SECTION_V, b, 0.8, 500.0, tmp_path / "g.helilog", safety=RELAXED)
    r = load_log(tmp_path / "g.helilog")
    i = int(np.argmax(np.diff(r.t)))
    assert r.t[i + 1] - r.t[i] >= 0.1
    # one forward-Euler step over 0.1 s (P11 dt = 45) throws x_hat off by ~0.3 rad
    assert np.abs(r.observer_error[i + 1: i + 20, :2]).max() < 0.01
    assert r.meta["substep_gaps"] is True


class RecordingController:
    """The real controller, keeping every call's (t, y, hold) and result."""

    def __init__(self, real) -> None:
        self.real, self.calls = real, []

    @property
    def needs_truth(self) -> bool:
        return self.real.needs_truth

    def step(self, t, y, truth=None, hold=None, rotor_speeds=None):
        u = self.real.step(t, y, truth, hold=hold, rotor_speeds=rotor_speeds)
        self.calls.append((t, y, hold, u))
        return u

    def __getattr__(self, name):  # the rest of the controller's interface
        return getattr(self.real, name)


def test_a_stall_is_crossed_under_the_held_command_on_interpolated_readings(
        monkeypatch, tmp_path) -> None:
    real, made = heli.controller, []
    monkeypatch.setattr(heli, "controller", lambda s: made.append(RecordingController(real(s)))
                        or made[-1])
    run(SECTION_V, Faulty(SECTION_V, "stall", at=150), 0.8, 500.0, tmp_path / "h.helilog",
        safety=RELAXED)
    calls = made[0].calls
    # the runs of held steps: the forced stall, and any the machine added
    gaps, k = [], 0
    while k < len(calls):
        if calls[k][2] is None:
            k += 1
            continue
        start = k
        while calls[k][2] is not None:
            k += 1
        gaps.append((start, k))  # calls[start:k] held; calls[k] the new sample
    assert max(stop - start for start, stop in gaps) >= 40  # 0.1 s at 500 Hz
    for start, stop in gaps:
        before, after = calls[start - 1], calls[stop]
        for t, y, hold, _ in calls[start:stop]:
            assert hold == before[3]  # the command written before the stall
            w = (t - before[0]) / (after[0] - before[0])  # on the line between the samples
            for j in range(2):
                assert abs(y[j] - (before[1][j] + w * (after[1][j] - before[1][j]))) < 1e-9


def test_a_scenario_without_oracle_signals_needs_no_truth(tmp_path) -> None:
    s = SECTION_V.with_({"observer.e_pos": "innovation", "observer.e_vel": "zero",
                         "observer.dead_zone_signal": "command", "controller.e5": "zero",
                         "controller.network_input": "estimate", "controller.yf_dot": "observer"})
    report = run(s, VirtualAero2(s), SHORT, 500.0, tmp_path / "n.helilog", safety=RELAXED)
    assert report.truth_source is None
    assert load_log(tmp_path / "n.helilog").meta["truth"] == {"needed": False, "source": None, "options": []}


def test_bad_settings_name_the_field() -> None:
    with pytest.raises(ConfigError, match="safety.voltage_limit must be a finite number > 0 and <= 24"):
        SafetyLimits(voltage_limit=30.0)
    with pytest.raises(ConfigError, match="duration must be a finite number > 0, got -1"):
        run(SECTION_V, VirtualAero2(SECTION_V), -1, 500.0)
    with pytest.raises(ConfigError, match="rate_hz"):
        run(SECTION_V, VirtualAero2(SECTION_V), 1.0, math.nan)


def test_realtime_priority_is_checked_and_restored() -> None:
    with pytest.raises(ConfigError, match="realtime_priority must be an integer in 1..99, got 0"):
        run(SECTION_V, VirtualAero2(SECTION_V), SHORT, 500.0, realtime_priority=0)
    if not hasattr(os, "sched_getscheduler"):
        pytest.skip("no SCHED_FIFO here")
    before = os.sched_getscheduler(0)
    try:
        report = run(SECTION_V, VirtualAero2(SECTION_V), SHORT, 500.0, safety=RELAXED, realtime_priority=10)
    except ConfigError as e:
        assert "needs permission" in str(e)
    else:
        assert report.reason == "completed"
    assert os.sched_getscheduler(0) == before


# -- signals and kill -9, in a subprocess ------------------------------------------------------

CHILD = r"""
import json, sys
import heli
from heli.hardware import VirtualAero2
from heli.realtime import SafetyLimits, run
s = heli.preset("exp_b_proposed").with_({"fault.Tf": 1.0})
b = VirtualAero2(s)
relaxed = SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None)
report = run(s, b, 30.0, 500.0, sys.argv[1], status=lambda st: print(f"t {st.t!r}", flush=True),
             status_interval=float(sys.argv[2]), safety=relaxed)
print(json.dumps({"reason": report.reason, "write": b.last_write, "enable": b.last_enable,
                  "led": b.last_led, "last_event": b.events[-1][1]}), flush=True)
"""


def child(log, interval: float) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(log), str(interval)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    guard = threading.Timer(40.0, p.kill)  # never hang the suite
    guard.daemon = True
    guard.start()
    return p


def read_until(p: subprocess.Popen, t_min: float) -> list[float]:
    """Sample times the child printed, up to the first >= t_min."""
    seen = []
    while not seen or seen[-1] < t_min:
        line = p.stdout.readline()
        if not line:
            pytest.fail(f"the child ended early: {p.stderr.read()}")
        seen.append(float(line.split()[1]))
    return seen


@pytest.mark.parametrize(("sig", "reason"), [(signal.SIGTERM, "terminated"), (signal.SIGINT, "interrupted")])
def test_signals_stop_the_loop_safely(sig, reason, tmp_path) -> None:
    p = child(tmp_path / "s.helilog", 0.1)
    read_until(p, 0.3)
    p.send_signal(sig)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    last = json.loads(out.strip().splitlines()[-1])
    assert last == {"reason": reason, "write": [0.0, 0.0], "enable": False,
                    "led": list(LED_STOPPED), "last_event": "close"}
    r = load_log(tmp_path / "s.helilog")
    assert r.reason == reason and r.end["signal"] == sig and r.t[-1] < 29.0


def test_kill_9_loses_at_most_the_flush_interval(tmp_path) -> None:
    p = child(tmp_path / "k.helilog", 1e-9)  # prints every sample, after it is logged
    produced = read_until(p, 1.0)
    p.kill()
    out, _ = p.communicate(timeout=30)
    produced += [float(line.split()[1]) for line in out.splitlines() if line.startswith("t ")]
    r = load_log(tmp_path / "k.helilog")
    assert r.reason == "incomplete" and r.end is None
    np.testing.assert_array_equal(r.t, produced[: len(r.t)])  # a prefix of what ran
    lost = produced[len(r.t):]
    assert not lost or lost[-1] - lost[0] < FLUSH_INTERVAL
    assert r.metrics["lambda_hat_final"] is not None and r.timing["periods"] == len(r.t)


# -- the log -------------------------------------------------------------------------------------

def test_writer_never_holds_more_than_the_flush_interval(tmp_path) -> None:
    path, rate = tmp_path / "w.helilog", 500.0
    w = LogWriter(path, {"rate_hz": rate}, rate)
    zeros = (0.0,) * (len(COLUMNS) - 1)
    for k in range(300):
        w.append((k / rate, *zeros))
        _, rows, end, intact = read_log(path)
        first_pending = rows[-1, 0] + 1 / rate if len(rows) else 0.0
        # what is not on disk, plus the period to come, spans at most the interval
        assert k / rate - first_pending + 1 / rate <= FLUSH_INTERVAL + 1e-9
        assert end is None and intact
    w.close({"reason": "completed"})
    _, rows, end, intact = read_log(path)
    assert len(rows) == 300 and end == {"reason": "completed"} and intact


def test_reader_stops_at_a_torn_or_corrupt_frame(tmp_path) -> None:
    path = tmp_path / "t.helilog"
    w = LogWriter(path, {"rate_hz": 500.0}, 500.0)
    for k in range(200):
        w.append((k / 500.0, *(1.0,) * (len(COLUMNS) - 1)))
    w.close({"reason": "completed"})
    data = path.read_bytes()
    path.write_bytes(data[:-5])  # the end record torn
    _, rows, end, intact = read_log(path)
    assert len(rows) == 200 and end is None and not intact
    bad = bytearray(data)
    bad[len(data) // 2] ^= 0xFF  # a flipped byte inside a data frame
    path.write_bytes(bytes(bad))
    _, rows, end, intact = read_log(path)
    assert 0 < len(rows) < 200 and not intact
    np.testing.assert_array_equal(rows[:, 0], np.arange(len(rows)) / 500.0)
    path.write_bytes(b"not a log")
    with pytest.raises(heli.HeliError, match="is not a heli log"):
        read_log(path)


@pytest.mark.parametrize("tf", [0.5, 5.0])
def test_python_metrics_match_the_core(tf) -> None:
    rate = 500.0
    s = SECTION_V.with_({"fault.Tf": tf, "simulation.t_end": 1.5, "simulation.mode": "sampled",
                         "simulation.sample_rate": rate, "simulation.record_dt": 1 / rate})
    res = heli.simulate(s)
    mine = run_metrics(res.t, res.x, res.x_hat, res.x_d, res.u, res.u_applied, res.lambda_hat,
                       tf=tf, lam=0.7)
    assert list(mine) == list(res.metrics)

    def same(a, b) -> bool:  # None where the core has no samples; else equal to summation order
        if isinstance(b, list):
            return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
        return a == pytest.approx(b, rel=1e-12) if isinstance(b, float) else a == b

    # a log holds no network terms: those metrics are the core's alone
    networks = {k for k in res.metrics if "network" in k or "activation" in k}
    for key, value in res.metrics.items():
        if key in networks:
            assert mine[key] is None or mine[key] == [None, None], (key, mine[key])
        else:
            assert same(mine[key], value), (key, mine[key], value)
    assert (mine["tracking_rms_post"][0] is None) == (tf >= 1.5)


# -- the command line ----------------------------------------------------------------------------

def test_heli_run_prints_status_and_summary(tmp_path) -> None:
    log = tmp_path / "cli.helilog"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    out = subprocess.run([sys.executable, "-m", "heli.cli", "run", "exp_b_proposed", "--backend", "virtual",
                          "--duration", "1.5", "--tf", "0.5", "--rate", "500", "--log", str(log),
                          "--watchdog", "1", "--no-overrun-budget"],
                         capture_output=True, text=True, timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    assert "lambda_hat" in out.stderr and "overruns" in out.stderr  # the status line
    for text in ("exp_b_proposed: completed", "tracking RMS", "period error p50", "p99", "max",
                 "overruns", "compute per step"):
        assert text in out.stdout
    print(out.stdout)
    assert load_log(log).reason == "completed"
    bad = subprocess.run([sys.executable, "-m", "heli.cli", "run", "exp_b_proposed", "--voltage-limit", "30",
                          "--log", str(tmp_path / "bad.helilog")], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "safety.voltage_limit" in bad.stderr
