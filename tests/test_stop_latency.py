"""Every wait of the real-time loop can be interrupted (robustness rule 2):
the rates, watchdog, jitter and stalls have physical bounds, values outside
them are a ConfigError before the log or the machine is touched, and a run at
the slowest legal rate stops within the stop latency of SIGTERM or SIGINT,
with 0 V written and the motors disabled."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import threading
import time

import pytest

import heli
from heli import ConfigError
from heli.cli import main
from heli.hardware.base import MAX_WATCHDOG_S, MIN_RATE_HZ, STOP_LATENCY_S, check_rate
from heli.realtime.pacing import SoftwarePacer
from heli.realtime.simclock import MAX_LATENCY_S, MAX_STALL_S, SimulatedClock, parse_latency, parse_stalls

#: What a signal may take to end a child run, s, on a loaded 2-core machine: the
#: stop latency, the safe stop and the log's end record, with room for the
#: scheduler (a hang is what this catches: before the rule it was forever).
END_WITHIN_S = 5.0


@pytest.mark.parametrize(("rate", "watchdog"), [(1e-9, 0.1), (MIN_RATE_HZ * 0.99, 0.5), (math.inf, 0.1),
                                                (500.0, MAX_WATCHDOG_S * 1.01), (500.0, 1e9),
                                                (500.0, 1e-3), (10.0, 0.1), (True, 0.1)])
def test_rates_and_watchdogs_outside_their_physical_bounds_are_config_errors(rate, watchdog) -> None:
    with pytest.raises(ConfigError) as e:
        check_rate(rate, watchdog)
    assert e.value.field in ("rate_hz", "watchdog_s") and repr(e.value.value) in str(e.value)


def test_the_bounds_admit_the_loop_s_working_range() -> None:
    for rate, watchdog in ((MIN_RATE_HZ, 0.1 + 1e-9), (500.0, 0.1), (1000.0, 0.005), (2000.0, MAX_WATCHDOG_S)):
        check_rate(rate, watchdog)
    assert MIN_RATE_HZ == 1 / STOP_LATENCY_S == 10.0


@pytest.mark.parametrize("text", [f"exponential:{MAX_LATENCY_S * 1.5}", "uniform:1e5", "exponential:inf"])
def test_jitter_beyond_a_second_is_refused(text) -> None:
    with pytest.raises(ConfigError, match="must be a number >= 0 and <= 1"):
        parse_latency(text)
    kind, value = text.split(":")
    with pytest.raises(ConfigError):
        SimulatedClock(latency=(kind, float(value)))


@pytest.mark.parametrize("text", [f"0.5:{MAX_STALL_S * 2}", "1:1e5", "2:0.1"])
def test_stalls_beyond_their_bounds_are_refused(text) -> None:
    with pytest.raises(ConfigError, match="stalls"):
        parse_stalls(text)


def test_the_bounded_values_pass() -> None:
    assert parse_latency(f"uniform:{MAX_LATENCY_S}") == ("uniform", MAX_LATENCY_S)
    assert parse_stalls(f"1:{MAX_STALL_S}") == (1.0, MAX_STALL_S)


@pytest.mark.parametrize("extra", [["--rate", "1e-9"], ["--watchdog", "1e9"], ["--rate", "5"],
                                   ["--clock", "simulated", "--stalls", "1:1e5"],
                                   ["--clock", "simulated", "--jitter", "exponential:1e5"]])
def test_heli_run_refuses_them_before_touching_anything(extra, tmp_path, capsys) -> None:
    log = tmp_path / "x.helilog"
    assert main(["run", "exp_b_proposed", "--duration", "1", "--log", str(log), "--quiet", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("heli: error: ") and "Traceback" not in err and not log.exists()


class FakeTime:
    """A clock that moves only when slept on, recording each sleep."""

    def __init__(self) -> None:
        self.now, self.sleeps = 0.0, []

    def clock(self) -> float:
        return self.now

    def sleep(self, s: float) -> None:
        self.sleeps.append(s)
        self.now += s


def test_the_pacer_sleeps_in_slices_and_returns_once_a_stop_is_requested() -> None:
    fake = FakeTime()
    pacer = SoftwarePacer(MIN_RATE_HZ, spin_s=0.0, clock=fake.clock, sleep=fake.sleep)
    pacer.begin()
    pacer.wait()
    pacer.finished(fake.now)
    pacer.wait()  # a whole period of 0.1 s, in slices of at most the stop latency
    assert fake.now == pytest.approx(0.1) and max(fake.sleeps) <= STOP_LATENCY_S
    pacer.finished(fake.now)
    slept = len(fake.sleeps)
    pacer.wait(lambda: True)  # a stop already requested: no sleep at all
    assert len(fake.sleeps) == slept and fake.now == pytest.approx(0.1)


def test_a_slice_longer_than_the_latency_is_never_asked_for() -> None:
    fake = FakeTime()
    pacer = SoftwarePacer(MIN_RATE_HZ, spin_s=0.0, clock=fake.clock, sleep=fake.sleep)
    pacer.period = 1e6  # as a rate of 1e-6 Hz would have it, had it passed the check
    pacer.begin()
    pacer.finished(fake.now)
    pacer.wait(lambda: fake.now > 0.35)
    assert fake.sleeps == [STOP_LATENCY_S] * 4


CHILD = r"""
import json, sys
import heli
from heli.hardware import VirtualAero2
from heli.realtime import SafetyLimits, run
s = heli.preset("exp_b_pid").with_({"baseline.rate_tau": 0.2})  # stable at 10 Hz
b = VirtualAero2(s)
limits = SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None)
print("started", flush=True)
report = run(s, b, 3600.0, 10.0, sys.argv[1], safety=limits)
print(json.dumps({"reason": report.reason, "write": b.last_write, "enable": b.last_enable}), flush=True)
"""


@pytest.mark.parametrize(("sig", "reason"), [(signal.SIGTERM, "terminated"), (signal.SIGINT, "interrupted")])
def test_the_slowest_run_ends_promptly_on_a_signal(sig, reason, tmp_path) -> None:
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(tmp_path / "slow.helilog")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    guard = threading.Timer(60.0, p.kill)  # never hang the suite
    guard.daemon = True
    guard.start()
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)  # well inside the hour-long run, a few periods in
    sent = time.monotonic()
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    took = time.monotonic() - sent
    guard.cancel()
    assert p.returncode == 0, err
    assert json.loads(out.strip().splitlines()[-1]) == {"reason": reason, "write": [0.0, 0.0], "enable": False}
    assert took < END_WITHIN_S, f"the run took {took:.2f} s to stop"
    r = heli.load_log(tmp_path / "slow.helilog")
    assert r.reason == reason and r.t[-1] < 60.0
