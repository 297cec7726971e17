"""The backends: the virtual Aero 2 against the plant it wraps (fake clock,
exact), and the Quanser backend through the test double of
``quanser.hardware`` in tests/quanser_double (channel map, units, watchdog,
the loop end to end)."""

from __future__ import annotations

import array
import importlib.util
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import heli
from heli import _core
from heli.errors import ConfigError, HardwareError
from heli.hardware import LED_RUNNING, LED_STOPPED, LED_WATCHDOG, VirtualAero2
from heli.hardware.quanser import DIGITAL_TWIN, QuanserAero2

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_hardware")

DOUBLE = Path(__file__).parent / "quanser_double"
Q_PITCH, Q_YAW = 2 * math.pi / 2880, 2 * math.pi / 4096
#: States of the virtual machine and of a PlantSim driven by hand agree to
#: round-off: same RK4 sub-steps over the same intervals.
EXACT = 1e-12


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture(scope="module")
def scenario() -> heli.Scenario:
    return heli.preset("exp_b_proposed")


def virtual(scenario, **kw) -> tuple[VirtualAero2, FakeClock]:
    clock = FakeClock()
    v = VirtualAero2(scenario, clock=clock, **kw)
    v.open(500.0, 1.0)
    v.enable(True)
    return v, clock


def reference(scenario, segments, **overrides) -> tuple[float, ...]:
    """PlantSim of the machine (24 V limit, the scenario's dead zone) over
    (u, duration) segments."""
    machine = scenario.with_({"saturation.enabled": True, "saturation.limit": 24.0, **overrides})
    p = _core.PlantSim(json.dumps(machine.to_dict()))
    for u, d in segments:
        p.advance(u, d)
    return p.state


# -- the virtual Aero 2 ---------------------------------------------------------------------

def test_angles_are_quantised_to_the_encoder_counts(scenario) -> None:
    v, _ = virtual(scenario)
    v.state = (0.1234, -0.5678, 0.5, -0.25)
    r = v.read()
    assert r.theta / Q_PITCH == pytest.approx(round(r.theta / Q_PITCH), abs=1e-9)
    assert r.psi / Q_YAW == pytest.approx(round(r.psi / Q_YAW), abs=1e-9)
    assert abs(r.theta - 0.1234) <= Q_PITCH / 2 and abs(r.psi + 0.5678) <= Q_YAW / 2
    assert (r.theta_dot, r.psi_dot) == (0.5, -0.25)  # rates="model", no noise: the plant's
    assert r.hardware_paced is False and not v.has_hardware_clock


def test_voltage_limit_dead_zone_and_enable_act_as_on_the_machine(scenario) -> None:
    v, clock = virtual(scenario)
    v.write(100.0, -100.0)  # beyond the amplifier: 24 V reaches the dead zone
    clock.now += 0.05
    v.read()
    np.testing.assert_allclose(v.state, reference(scenario, [((24.0, -24.0), 0.05)]), atol=EXACT)
    v, clock = virtual(scenario)
    v.write(0.3, -0.3)  # inside the dead zone (hl = -0.4 < u < hr = 0.5): nothing moves
    clock.now += 0.1
    v.read()
    assert v.state == (0.0, 0.0, 0.0, 0.0)
    v, clock = virtual(scenario, dead_zone=False)
    v.write(0.3, -0.3)
    clock.now += 0.1
    v.read()
    np.testing.assert_allclose(v.state, reference(scenario, [((0.3, -0.3), 0.1)],
                                                  **{"dead_zone.enabled": False}), atol=EXACT)
    v.enable(False)  # amplifiers off: 0 V whatever was written
    before = v.state
    v.write(10.0, 10.0)
    clock.now += 0.1
    v.read()
    np.testing.assert_allclose(v.state, reference(scenario, [((0.3, -0.3), 0.1), ((0.0, 0.0), 0.1)],
                                                  **{"dead_zone.enabled": False}), atol=EXACT)
    assert v.state != before


def test_input_delay_switches_the_input_at_the_delayed_instant(scenario) -> None:
    v, clock = virtual(scenario, input_delay=0.02)
    v.write(8.0, 6.0)
    clock.now += 0.01
    v.read()
    assert v.state == (0.0, 0.0, 0.0, 0.0)
    clock.now += 0.04
    v.read()
    np.testing.assert_allclose(v.state, reference(scenario, [((0.0, 0.0), 0.02), ((8.0, 6.0), 0.03)]),
                               atol=EXACT)


def test_noise_is_seeded_and_has_the_configured_spread(scenario) -> None:
    def readings(seed):
        v, clock = virtual(scenario, rate_noise=(0.1, 0.2), position_noise=0.01, seed=seed)
        out = []
        for _ in range(2000):
            clock.now += 0.002
            r = v.read()
            out.append((r.theta, r.psi, r.theta_dot, r.psi_dot))
        return np.array(out)

    a, b, c = readings(1), readings(1), readings(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # at rest: the rates are pure noise; std within 10 % of the setting (2000 samples: ~1.6 % s.e.)
    assert np.std(a[:, 2]) == pytest.approx(0.1, rel=0.1) and np.std(a[:, 3]) == pytest.approx(0.2, rel=0.1)
    assert np.std(a[:, 0]) == pytest.approx(0.01, rel=0.1)


def test_difference_rates_come_from_the_quantised_angles(scenario) -> None:
    v, clock = virtual(scenario, rates="difference")
    v.state = (0.0, 0.0, 1.0, -2.0)
    clock.now += 0.001
    r1 = v.read()
    clock.now += 0.002
    r2 = v.read()
    assert r2.theta_dot == pytest.approx((r2.theta - r1.theta) / 0.002, rel=1e-9)
    assert r2.psi_dot == pytest.approx((r2.psi - r1.psi) / 0.002, rel=1e-9)


def test_watchdog_expiry_removes_the_input_and_fails_the_next_read(scenario) -> None:
    clock = FakeClock()
    v = VirtualAero2(scenario, clock=clock)
    v.open(500.0, 0.05)
    v.enable(True)
    v.write(10.0, 10.0)
    clock.now += 0.12
    with pytest.raises(HardwareError, match="watchdog expired"):
        v.read()
    assert v.watchdog_expired and v.events[-1][1] == "watchdog expired"
    assert v.events[-1][0] == pytest.approx(0.05, abs=1e-9)
    np.testing.assert_allclose(v.state, reference(scenario, [((10.0, 10.0), 0.05), ((0.0, 0.0), 0.07)]),
                               atol=EXACT)


def test_calls_are_recorded_and_currents_follow_the_applied_voltage(scenario) -> None:
    v, clock = virtual(scenario)
    v.led(*LED_RUNNING)
    v.write(5.0, -6.0)
    clock.now += 0.01
    r = v.read()
    dz = scenario.dead_zone
    assert r.currents == pytest.approx((dz.br[0] * (5.0 - dz.hr[0]) / 8.4, dz.bl[1] * (-6.0 - dz.hl[1]) / 8.4))
    v.write(0.0, 0.0)
    v.enable(False)
    v.led(*LED_STOPPED)
    v.close()
    v.close()  # idempotent
    assert [w[1:] for w in v.writes] == [(5.0, -6.0), (0.0, 0.0)]
    assert [e[1] for e in v.enables] == [True, False]
    assert v.last_write == (0.0, 0.0) and v.last_enable is False and v.last_led == LED_STOPPED
    assert v.events[-1][1] == "close"
    with pytest.raises(HardwareError, match="not open"):
        v.read()


@pytest.mark.parametrize(("kw", "field"), [({"rates": "tach"}, "rates"), ({"input_delay": -1.0}, "input_delay"),
                                           ({"voltage_limit": 30.0}, "voltage_limit"),
                                           ({"rate_noise": -0.1}, "rate_noise")])
def test_bad_virtual_settings_name_the_field(scenario, kw, field) -> None:
    with pytest.raises(ConfigError) as e:
        VirtualAero2(scenario, **kw)
    assert e.value.field == field and field in str(e.value)


# -- the Quanser backend ----------------------------------------------------------------------

def test_importing_heli_imports_no_hardware_library() -> None:
    code = ("import sys, heli; assert 'quanser' not in sys.modules and 'heli.hardware.quanser' not in sys.modules;"
            "import heli.hardware, heli.realtime, heli.realtime.cli; assert 'quanser' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.skipif(importlib.util.find_spec("quanser") is not None, reason="a Quanser SDK is installed")
def test_missing_sdk_is_a_clear_error() -> None:
    from heli.errors import MissingDependencyError

    with pytest.raises(MissingDependencyError, match="Quanser SDK") as e:
        QuanserAero2("0").open(500.0, 0.1)
    assert "apt-get install quanser-sdk" in str(e.value) and "--backend virtual" in str(e.value)


@pytest.fixture
def double(monkeypatch, scenario):
    """The test double on sys.path with a simulated Aero 2 installed."""
    monkeypatch.syspath_prepend(str(DOUBLE))
    from quanser.hardware import _device

    yield _device.install(scenario)
    for name in [m for m in sys.modules if m == "quanser" or m.startswith("quanser.")]:
        del sys.modules[name]


def test_the_double_checks_buffer_types(double) -> None:
    from quanser.hardware import HIL

    card = HIL("quanser_aero2_usb", "0")
    with pytest.raises(TypeError):
        card.write_analog([0, 1], 2, array.array("d", [0.0, 0.0]))  # a list is no buffer
    with pytest.raises(TypeError):
        card.write_analog(array.array("I", [0, 1]), 2, array.array("f", [0.0, 0.0]))  # float32
    card.write_analog(np.array([0, 1], dtype=np.uint32), 2, np.zeros(2))  # numpy works as in the API
    card.close()


def test_channel_map_units_and_watchdog_setup(double) -> None:
    b = QuanserAero2(DIGITAL_TWIN)
    b.open(500.0, 0.5)
    assert double.board_id == DIGITAL_TWIN and b.has_hardware_clock and b.overflow == "wait"
    assert double.expiration == {"analog": {0: 0.0, 1: 0.0}, "digital": {0: 0, 1: 0},
                                 "other": dict(zip((11000, 11001, 11002), LED_WATCHDOG))}
    double.state = (0.3, -0.5, 1.25, -2.5)
    r = b.read()
    assert r.hardware_paced and r.t == 0.0
    assert r.theta == pytest.approx(round(0.3 / Q_PITCH) * Q_PITCH, abs=1e-12)  # encoder 2, 2880/rev
    assert r.psi == pytest.approx(round(-0.5 / Q_YAW) * Q_YAW, abs=1e-12)  # encoder 3, 4096/rev
    assert (r.theta_dot, r.psi_dot) == pytest.approx((1.25, -2.5), rel=1e-12)  # 14002/14003 counts/s
    assert b.read().t == pytest.approx(1 / 500)  # the next hardware sample
    b.write(3.0, -30.0)
    b.enable(True)
    b.led(0.1, 0.2, 0.3)
    assert double.outputs == {"analog": {0: 3.0, 1: -24.0}, "digital": {0: 1, 1: 1},
                              "other": {11000: 0.1, 11001: 0.2, 11002: 0.3}}
    r = b.read()  # the rotors ran 3 V / 24 V through the dead zone
    dz = heli.preset("exp_b_proposed").dead_zone
    assert r.currents == pytest.approx((dz.br[0] * (3.0 - dz.hr[0]) / 8.4,
                                        dz.bl[1] * (-24.0 - dz.hl[1]) / 8.4))
    b.close()
    assert [h[0] for h in double.history[-4:]] == ["task_stop", "task_delete", "watchdog_stop", "close"]
    b.close()  # idempotent


def test_encoders_are_zeroed_at_open(double) -> None:
    double.state = (0.2, 0.4, 0.0, 0.0)
    b = QuanserAero2("0")
    b.open(500.0, 0.5)
    r = b.read()
    assert (r.theta, r.psi) == (0.0, 0.0) and b.overflow == "overwrite"
    b.close()


def test_watchdog_expiry_on_the_card(double) -> None:
    b = QuanserAero2("0")
    b.open(500.0, 0.05)
    b.read()
    b.enable(True)
    b.write(5.0, 5.0)
    time.sleep(0.12)  # Python "stalls": the card's watchdog takes over
    with pytest.raises(HardwareError, match="watchdog expired"):
        b.read()
    assert double.outputs["analog"] == {0: 0.0, 1: 0.0} and double.outputs["digital"] == {0: 0, 1: 0}
    assert tuple(double.outputs["other"].values()) == LED_WATCHDOG
    with pytest.raises(HardwareError, match="watchdog has expired"):
        b.write(1.0, 1.0)  # the card refuses access until cleared
    b.close()


def test_the_loop_end_to_end_through_the_quanser_api(double, scenario, tmp_path) -> None:
    from heli.realtime import SafetyLimits, load_log, run

    s = scenario.with_({"fault.Tf": 1.0})
    relaxed = SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None)  # as in test_realtime
    report = run(s, QuanserAero2("0"), 2.0, 500.0, tmp_path / "q.helilog", safety=relaxed)
    r = load_log(tmp_path / "q.helilog")
    assert report.reason == "completed" and r.meta["pacing"] == "hardware clock"
    np.testing.assert_allclose(np.diff(r.t), 1 / 500, rtol=0, atol=1e-12)  # the card's clock
    # the bound of test_realtime's virtual runs (same plant, same quantisation)
    assert np.abs(r.tracking_error).max() < 0.15
    assert abs(r.lambda_hat[-1] - 0.7) < 0.05 * 0.7
    writes = [h for h in double.history if h[0] in ("analog", "digital", "other")]
    assert writes[-3:] == [("analog", {0: 0.0, 1: 0.0}), ("digital", {0: 0, 1: 0}),
                           ("other", dict(zip((11000, 11001, 11002), LED_STOPPED)))]
    assert double.history[-1][0] == "close" and not double.open


# -- the safe stop when writes fail (the watchdog is the last defence) ------------------------

def _await(predicate, timeout: float = 2.0) -> bool:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


def test_outputs_persist_after_close_until_the_watchdog_expires(double) -> None:
    """The double is faithful where it matters: closing the card leaves the
    amplifier's outputs; only a running watchdog's expiry cuts them."""
    from quanser.hardware import HIL

    b = QuanserAero2("0")
    b.open(500.0, 0.05)
    b.read()
    b.enable(True)
    b.write(-2.12, -3.79)
    b._card.close()  # closed with the watchdog still running
    assert double.outputs["analog"] == {0: -2.12, 1: -3.79}  # at once: still live
    assert _await(lambda: double.outputs["digital"] == {0: 0, 1: 0})
    assert double.outputs["analog"] == {0: 0.0, 1: 0.0} and double.outputs["digital"] == {0: 0, 1: 0}
    assert tuple(double.outputs["other"].values()) == LED_WATCHDOG
    # with the watchdog stopped first, nothing cuts them
    d2 = __import__("quanser.hardware._device", fromlist=["install"]).install(heli.preset("exp_b_proposed"))
    card = HIL("quanser_aero2_usb", "0")
    card.watchdog_start(0.05)
    card.write_digital(array.array("I", [0, 1]), 2, array.array("b", [1, 1]))
    card.write_analog(array.array("I", [0, 1]), 2, array.array("d", [-2.12, -3.79]))
    card.watchdog_stop()
    card.close()
    time.sleep(0.2)
    assert d2.outputs["analog"] == {0: -2.12, 1: -3.79} and d2.outputs["digital"] == {0: 1, 1: 1}


def test_a_watchdog_expiry_inside_a_stall_cuts_the_voltage_at_the_expiry(double, scenario) -> None:
    b = QuanserAero2("0")  # "overwrite": the stall's samples are lost, the plant runs through it
    b.open(500.0, 0.05)
    b.read()
    b.enable(True)
    b.write(8.0, 8.0)
    b.read()
    task = double.tasks[0]
    x0, k0 = double.state, task.next - 1
    time.sleep(0.3)  # past the 0.1 s buffer: the plant runs through the lost samples
    with pytest.raises(HardwareError, match="watchdog expired"):
        b.read()
    k1, period = task.next - 1, 1 / 500
    t_expiry = double.expired_at - task.t_start
    assert k0 * period < t_expiry < k1 * period  # inside the stall
    machine = scenario.with_({"saturation.enabled": True, "saturation.limit": 24.0})
    p = _core.PlantSim(json.dumps(machine.to_dict()))
    p.state = x0
    p.advance((8.0, 8.0), t_expiry - k0 * period)
    p.advance((0.0, 0.0), k1 * period - t_expiry)
    np.testing.assert_allclose(double.state, p.state, atol=1e-9)
    # the voltage did not act over the whole stall
    p.state = x0
    p.advance((8.0, 8.0), (k1 - k0) * period)
    assert abs(p.state[2] - double.state[2]) > 0.2 * abs(p.state[2])  # the pitch rate
    b.close()


def _fail_from(double, t_fail: float, kinds: dict):
    """A status callback that makes the double's writes of ``kinds`` fail from
    run time ``t_fail`` on."""
    def status(s) -> None:
        if s.t >= t_fail and not double.fail_writes:
            double.fail_writes.update(kinds)
    return status


def test_failed_safe_writes_leave_the_watchdog_running_to_cut_the_outputs(double, scenario, tmp_path) -> None:
    from heli.errors import SafeStopError
    from heli.hardware import LED_FAULT
    from heli.realtime import SafetyLimits, load_log, run

    s = scenario.with_({"fault.Tf": 1.0})
    limits = SafetyLimits.for_scenario(s, watchdog_s=0.05, overrun_budget=None)
    status = _fail_from(double, 0.3, {"analog": math.inf, "digital": math.inf})
    with pytest.raises(SafeStopError) as e:
        run(s, QuanserAero2("0"), 2.0, 500.0, tmp_path / "f.helilog", safety=limits, status=status,
            status_interval=0.05)
    assert e.value.stop.watchdog == "expired" and isinstance(e.value.run_error, HardwareError)
    kinds = [h[0] for h in double.history]
    assert "watchdog_stop" not in kinds and "watchdog_expired" in kinds
    assert kinds.count("analog_failed") == 1 + 3  # the loop's write, then three tries of 0 V
    assert not double.open
    for _ in range(2):  # at once, and 0.2 s later: cut by the watchdog, not left live
        assert double.outputs["analog"] == {0: 0.0, 1: 0.0} and double.outputs["digital"] == {0: 0, 1: 0}
        assert tuple(double.outputs["other"].values()) == LED_WATCHDOG
        time.sleep(0.2)
    end = load_log(tmp_path / "f.helilog").end
    assert end["stop"] == {"zero_volts": False, "disabled": False, "led": list(LED_FAULT),
                           "watchdog": "expired", "errors": end["stop"]["errors"]}
    assert len(end["stop"]["errors"]) == 2 and "tried 3 times" in end["stop"]["errors"][0]


def test_a_safe_write_that_fails_once_is_retried(double, scenario, tmp_path) -> None:
    from heli.realtime import SafetyLimits, load_log, run

    s = scenario.with_({"fault.Tf": 1.0})
    limits = SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None)
    # the loop's write fails, then the first two tries of 0 V; the third holds
    status = _fail_from(double, 0.3, {"analog": 3})
    with pytest.raises(HardwareError, match="write_analog") as e:
        run(s, QuanserAero2("0"), 2.0, 500.0, tmp_path / "r.helilog", safety=limits, status=status,
            status_interval=0.05)
    assert type(e.value) is HardwareError  # the run's error, not a failed stop
    writes = [h for h in double.history if h[0] in ("analog", "digital", "other", "watchdog_stop")]
    assert writes[-4:] == [("analog", {0: 0.0, 1: 0.0}), ("digital", {0: 0, 1: 0}),
                           ("other", dict(zip((11000, 11001, 11002), LED_STOPPED))), ("watchdog_stop", {})]
    end = load_log(tmp_path / "r.helilog").end
    assert end["stop"] == {"zero_volts": True, "disabled": True, "led": list(LED_STOPPED),
                           "watchdog": "stopped", "errors": []}


def test_heli_run_exits_3_when_the_safe_stop_fails(double, tmp_path, capsys) -> None:
    import threading

    from heli.cli import main

    timer = threading.Timer(0.3, lambda: double.fail_writes.update({"analog": math.inf, "digital": math.inf}))
    timer.start()
    try:
        code = main(["run", "exp_b_proposed", "--backend", "quanser", "--duration", "3", "--quiet",
                     "--watchdog", "0.05", "--no-overrun-budget", "--log", str(tmp_path / "c.helilog")])
    finally:
        timer.cancel()
    assert code == 3
    assert "SAFE STOP FAILED" in capsys.readouterr().err
    assert "watchdog_stop" not in [h[0] for h in double.history]
