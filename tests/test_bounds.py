"""Bounds on a run: the step budget (no overflow, no endless run), Ctrl-C
inside the Rust loops, and divergence on the physical envelope and the
command limit, in simulation and in the real-time loop."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import heli
from heli.errors import ConfigError
from heli.realtime import SafetyError, SafetyLimits, load_log, run

#: A run far longer than any test: minutes of Rust work if it were not stopped.
LONG = {"simulation.t_end": 3000.0}
#: How long a cancelled run may take to stop, s, in these tests: generous for a
#: loaded machine (the loops ask every 4096 steps, about 30 ms of a 256-node
#: run; the latency measured is printed), and far below the run's length.
STOP_BOUND = 5.0


# -- the step budget -------------------------------------------------------------------

@pytest.mark.parametrize("overrides", [
    {"simulation.t_end": 1e20},
    {"simulation.dt": 1e-12, "simulation.record_dt": 1e-3},
    {"simulation.t_end": 1e9, "simulation.record_dt": 100.0},
])
def test_a_run_beyond_the_step_budget_is_refused_with_its_count(overrides) -> None:
    with pytest.raises(ConfigError) as e:
        heli.preset("case_b_proposed").with_(overrides)
    assert e.value.field == "simulation.t_end"
    assert "steps" in str(e.value) and "max_steps" in str(e.value)


def test_the_budget_is_a_setting() -> None:
    s = heli.preset("case_b_proposed").with_({"simulation.t_end": 2.0})  # 2 s / 1e-4 s: 20000 steps
    with pytest.raises(ConfigError, match="2.0000e4 steps"):
        s.with_({"simulation.max_steps": 19_999})
    assert s.with_({"simulation.max_steps": 20_000}).simulation.max_steps == 20_000


def test_an_overflowing_horizon_is_one_invalid_sweep_row() -> None:
    base = heli.preset("case_b_proposed").with_({"simulation.t_end": 0.05})
    table = heli.run_sweep(base, {"simulation.t_end": [1e20, 0.05]}, progress=False)
    assert list(table["status"]) == ["invalid", "ok"]
    assert table["field"].iloc[0] == "simulation.t_end"


# -- Ctrl-C inside the Rust loops --------------------------------------------------------

_CHILD = textwrap.dedent("""
    import signal, sys, time, heli
    from heli import _core
    # A shell's background job starts with SIGINT ignored, and so would this
    # child: Python then installs no KeyboardInterrupt handler. Ctrl-C at a
    # terminal finds the handler in place; so must the test.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    what = sys.argv[1]
    s = heli.preset("case_b_proposed").with_({"simulation.t_end": 3000.0})
    try:
        print("started", flush=True)
        if what == "simulate":
            heli.simulate(s)
        elif what == "batch":
            import json
            _core.run_batch([json.dumps(s.to_dict())] * 2)
        elif what == "sweep":
            from concurrent.futures import ThreadPoolExecutor
            with ThreadPoolExecutor(2) as pool:
                heli.run_sweep(s, {"observer.r1": [0.7, 0.8]}, executor=pool, progress=False, chunk_size=1)
    except KeyboardInterrupt:
        print(f"interrupted {time.monotonic()}", flush=True)
        sys.exit(130)
    print("finished", flush=True)
""")


@pytest.mark.parametrize("what", ["simulate", "batch", "sweep"])
def test_ctrl_c_stops_a_long_run(what) -> None:
    p = subprocess.Popen([sys.executable, "-c", _CHILD, what], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "started"
        time.sleep(1.0)  # well inside the Rust loop
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 130, err
    stopped = float(out.split()[-1])
    print(f"\n{what}: KeyboardInterrupt {stopped - sent:.3f} s after SIGINT")
    assert stopped - sent < STOP_BOUND


# -- divergence: the envelope and the command limit ----------------------------------------

@pytest.mark.parametrize(("overrides", "reason"), [
    ({"simulation.envelope.pitch": 0.1}, "simulation.envelope.pitch"),
    ({"simulation.envelope.yaw_error": 1e-4}, "simulation.envelope.yaw_error"),
    ({"simulation.envelope.rate": 0.1}, "simulation.envelope.rate"),
    ({"simulation.command_limit": 500.0}, "simulation.command_limit"),  # the fault spike
])
def test_leaving_a_bound_is_a_divergence_with_its_reason(overrides, reason) -> None:
    s = heli.preset("case_b_proposed").with_({**overrides, "simulation.t_end": 12.0})
    r = heli.simulate(s)
    m = r.metrics
    assert r.status == "diverged" and m["diverged_reason"] == reason
    assert m["diverged_value"] > m["diverged_bound"] == pytest.approx(next(iter(overrides.values())))
    assert all(m[name] is None for name in heli.run.result.METRIC_NAMES)
    assert r.divergence.startswith(f"diverged at t = {m['t_diverged']:.4g} s ({reason}: ")
    # the run stops where the bound is first broken
    assert r.t[-1] < m["t_diverged"]


def test_a_pitch_bound_is_broken_where_the_reference_leaves_it() -> None:
    # x_d = 0.28 sin t tracked to a few mrad: |theta| > 0.1 near t = asin(0.1 / 0.28)
    r = heli.simulate(heli.preset("case_b_proposed").with_({"simulation.envelope.pitch": 0.1,
                                                            "simulation.t_end": 2.0}))
    assert r.metrics["t_diverged"] == pytest.approx(math.asin(0.1 / 0.28), abs=0.02)


def test_a_runaway_preset_is_diverged_not_ok() -> None:
    # The measured form with the paper's model on the Aero 2 plant runs away
    # (docs/measured-signals.md): before the envelope it ended "ok" at 2e11 V.
    r = heli.simulate(heli.preset("exp_b_proposed_measured"))
    assert r.status == "diverged" and r.metrics["diverged_reason"] in (
        "simulation.command_limit", "simulation.envelope.pitch", "simulation.envelope.rate")
    assert r.metrics["tracking_rms_post"] is None


def test_the_envelope_can_be_switched_off() -> None:
    s = heli.preset("case_b_proposed").with_({"simulation.envelope.enabled": False,
                                              "simulation.envelope.pitch": 0.1, "simulation.t_end": 1.0})
    assert heli.simulate(s).status == "ok"


def test_the_real_time_loop_stops_on_the_envelope(tmp_path) -> None:
    from heli.hardware import VirtualAero2

    s = heli.preset("exp_b_proposed").with_({"fault.Tf": 1.0, "simulation.envelope.pitch": 0.05})
    limits = SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None)
    b = VirtualAero2(s)
    with pytest.raises(SafetyError) as e:
        run(s, b, 5.0, 500.0, tmp_path / "e.helilog", safety=limits)
    assert e.value.field == "simulation.envelope.pitch" and abs(e.value.value) > 0.05
    log = load_log(tmp_path / "e.helilog")
    assert log.reason == "diverged" and log.end["t_diverged"] < 5.0
    assert b.last_write == (0.0, 0.0) and b.last_enable is False


def test_a_rate_the_loop_cannot_hold_is_refused(tmp_path) -> None:
    from heli.hardware import VirtualAero2
    from heli.realtime.loop import MAX_RATE_HZ

    s = heli.preset("exp_b_proposed")
    with pytest.raises(ConfigError) as e:
        run(s, VirtualAero2(s), 1.0, 1e6, tmp_path / "r.helilog")
    assert e.value.field == "rate_hz" and f"{MAX_RATE_HZ:g}" in str(e.value)
    assert not (tmp_path / "r.helilog").exists()
