"""The virtual Aero 2 that behaves like the machine (docs/twin.md): the rotor
model against the measured 8 V step through the bindings, the fit that gave
its defaults, the virtual and Quanser backends' rotor speeds and currents, the
log, and the rehearsal on a simulated clock."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import heli
from heli import _core
from heli.config import PlantParams, Rotor
from heli.hardware import VirtualAero2
from heli.realtime import run
from heli.realtime.log import load_log
from heli.design.rotor_step import FRACTIONS, crossing_times, fit, read_step

#: The issue's tolerance on the step's crossing times and final current.
STEP_TOL = 0.15
#: The defaults are the fit rounded to three significant figures.
ROUNDED = 5e-3
DOUBLE = Path(__file__).parent / "quanser_double"


def twin(**overrides) -> heli.Scenario:
    return heli.preset("exp_b_proposed").with_({"plant": PlantParams.aero2_twin(), **overrides})


def held_step(scenario: heli.Scenario, volts: float, secs: float, dt: float = 1e-3):
    """(t, speeds of rotor 0, currents of rotor 0) of PlantSim under a held command."""
    p = _core.PlantSim(json.dumps(scenario.to_dict()))
    t, w, i = [0.0], [p.rotor_speeds[0]], [p.currents[0] if p.currents else math.nan]
    for k in range(round(secs / dt)):
        p.advance((volts, 0.0), dt)
        t.append((k + 1) * dt)
        w.append(p.rotor_speeds[0])
        i.append(p.currents[0] if p.currents else math.nan)
    return np.array(t), np.array(w), np.array(i)


def test_plant_sim_reproduces_the_measured_step() -> None:
    step = read_step()
    measured = crossing_times(step.t, step.speed / step.final_speed)
    t, w, i = held_step(twin(**{"dead_zone.enabled": False}), step.volts, 2.0)
    model = crossing_times(t, w / w[t >= 1.5].mean())
    for f, m, d in zip(FRACTIONS, model, measured):
        assert abs(m / d - 1) <= STEP_TOL, f"{f}: model {m:.4f} s, measured {d:.4f} s"
    assert abs(i[t >= 1.5].mean() / step.final_current - 1) <= STEP_TOL


def test_the_defaults_are_the_fit() -> None:
    f, d = fit(), Rotor()
    for name in ("J_prop", "b", "amp_tau"):
        assert getattr(f, name) == pytest.approx(getattr(d, name), rel=ROUNDED), name
    assert f.tau_first_order == pytest.approx(d.tau, rel=ROUNDED)
    assert f.rms < 0.01  # the normalised speed within 1 % RMS


class FakeClock:
    def __init__(self) -> None:
        self.now = 10.0

    def __call__(self) -> float:
        return self.now


def test_the_virtual_aero2_uses_the_rotor_model() -> None:
    s = twin(**{"dead_zone.enabled": False})
    r = s.plant.rotor
    w_per_volt = r.kt / (r.Rm * r.b + r.kt * r.km)
    readings = {}
    for name, scenario in (("twin", s), ("bare", s.with_({"plant.rotor.model": "off"}))):
        clock = FakeClock()
        v = VirtualAero2(scenario, clock=clock)
        v.open(500.0, 1.0)
        v.enable(True)
        v.write(8.0, 0.0)
        clock.now += 0.18  # the measured step's 63 % time
        readings[name] = v.read()
    twin_r, bare_r = readings["twin"], readings["bare"]
    # On the twin the rotor is near 63 % of its final speed; without rotors the
    # plant receives 8 V at once (the steady-state speed).
    assert twin_r.rotor_speeds[0] / (8.0 * w_per_volt) == pytest.approx(0.63, abs=0.05)
    assert bare_r.rotor_speeds[0] == pytest.approx(8.0 * w_per_volt, rel=1e-12)
    # The motor's current (V - km w) / Rm, not the stand-in V / Rm.
    i = (8.0 - r.km * twin_r.rotor_speeds[0]) / r.Rm
    assert twin_r.currents[0] == pytest.approx(i, rel=0.02)  # the amplifier's voltage lags ~8 ms
    assert bare_r.currents[0] == pytest.approx(8.0 / 8.4, rel=1e-12)


def test_the_current_limit_holds_through_the_bindings() -> None:
    _, _, i = held_step(twin(**{"dead_zone.enabled": False}), 24.0, 0.2, dt=1e-4)
    assert np.abs(i).max() == pytest.approx(2.0, rel=1e-12)


@pytest.fixture
def double(monkeypatch):
    monkeypatch.syspath_prepend(str(DOUBLE))
    from quanser.hardware import _device

    yield _device.install(twin())
    for name in [m for m in sys.modules if m == "quanser" or m.startswith("quanser.")]:
        del sys.modules[name]


def test_the_quanser_backend_reads_the_rotor_tachometers(double) -> None:
    from heli.hardware.quanser import QuanserAero2

    b = QuanserAero2("0")
    b.open(500.0, 1.0)
    b.enable(True)
    b.write(10.0, -6.0)
    for _ in range(25):  # 50 ms of hardware samples: the rotors spin up
        r = b.read()
    w, i = double.plant.rotor_speeds, double.plant.currents
    b.close()
    # counts/s of the 2048-count rotor encoders, back to rad/s
    assert r.rotor_speeds[0] > 10.0 and r.rotor_speeds[1] < -5.0
    assert r.rotor_speeds == pytest.approx(w, rel=1e-12)
    assert r.currents == pytest.approx(i, rel=1e-12)  # analog in 0, 1: the motor model's


def test_the_log_keeps_the_rotor_speeds(tmp_path) -> None:
    s = twin()
    run(s, VirtualAero2(s), 0.3, 500.0, tmp_path / "r.helilog", handle_signals=False)
    sig = load_log(tmp_path / "r.helilog").signals
    w = np.stack([sig["rotor_speed_0"], sig["rotor_speed_1"]], axis=1)
    assert np.isfinite(w).all() and np.abs(w).max() > 1.0


def rehearse(tmp_path, name, duration, scenario=None, **clock):
    """A rehearsal of the Section V controller (on the plant without rotors unless
    ``scenario`` says otherwise) on a simulated clock."""
    from heli.realtime.simclock import SimulatedClock

    s = scenario or heli.preset("exp_b_proposed")
    sim = SimulatedClock(**clock)
    v = VirtualAero2(s, clock=sim.now, position_noise=1e-4, seed=3)
    report = run(s, v, duration, 500.0, tmp_path / name, clock=sim, handle_signals=False)
    return report, load_log(tmp_path / name), sim


def test_a_rehearsal_on_a_simulated_clock_is_a_run_with_the_same_log(tmp_path) -> None:
    from heli.realtime.log import COLUMNS

    report, log, sim = rehearse(tmp_path, "r.helilog", 30.0)
    # The loop's work takes its real time, so a hiccup of the host can still
    # make a period late and skip some, as on the machine.
    assert report.reason == "completed"
    assert report.periods + report.timing["missed_periods"] == pytest.approx(15000, abs=1)
    assert sim.slept > 25.0  # the waits were skipped, not slept
    assert list(log.meta["columns"]) == list(COLUMNS) and log.meta["clock"]["kind"] == "simulated"
    # Paced on the simulated clock: a sample per period (to the real time of a read).
    assert np.median(np.diff(log.t)) == pytest.approx(1 / 500.0, abs=1e-4)
    assert log.metrics["lambda_hat_final"] == pytest.approx(0.7, abs=0.05)


def test_a_ticking_simulated_clock_makes_a_rehearsal_reproducible(tmp_path) -> None:
    """With ``tick`` the host's clock is never read: two rehearsals, jitter and
    stalls included, write the same rows bit for bit whatever the load."""
    from heli.errors import ConfigError
    from heli.realtime.simclock import MAX_TICK_S, SimulatedClock

    clock = {"tick": 2e-6, "latency": ("exponential", 5e-5), "stalls": (0.01, 0.02), "seed": 5}
    runs = [rehearse(tmp_path, f"t{k}.helilog", 2.0, **clock) for k in range(2)]
    (report, log, sim), (_, again, _) = runs
    assert report.reason == "completed" and sim.stall_count > 0 and log.meta["clock"]["tick"] == 2e-6
    assert np.array_equal(log.t, again.t) and np.array_equal(log.u, again.u) and np.array_equal(log.x, again.x)
    assert np.array_equal(log.tracking_error, again.tracking_error)
    for bad in (0.0, -1e-6, 2 * MAX_TICK_S, math.nan, True, "1e-6"):
        with pytest.raises(ConfigError, match="tick"):
            SimulatedClock(tick=bad)


def test_injected_stalls_are_crossed_under_the_held_command(tmp_path) -> None:
    report, log, sim = rehearse(tmp_path, "s.helilog", 4.0, latency=("exponential", 5e-5),
                                stalls=(0.01, 0.02), seed=5)
    gaps = np.diff(log.t)
    assert sim.stall_count > 5  # about 0.01 * 2000
    # each stall is a gap in the log, but for one at the run's very end
    assert sim.stall_count - 1 <= (gaps >= 0.02).sum() <= sim.stall_count
    assert report.timing["missed_periods"] >= 9 * (sim.stall_count - 1)  # 10 periods per stall
    assert log.meta["substep_gaps"] is True and report.reason == "completed"
    assert np.abs(log.observer_error[:, :2]).max() < 0.05  # crossed in sub-steps, not one Euler step


def test_the_simulated_clock_is_checked() -> None:
    from heli.errors import ConfigError
    from heli.realtime.simclock import parse_latency, parse_stalls

    assert parse_latency("uniform:1e-4") == ("uniform", 1e-4)
    assert parse_stalls("0.5:0.01") == (0.5, 0.01)
    for bad in ("normal:1", "exponential:-1", "exponential:"):
        with pytest.raises(ConfigError, match="jitter"):
            parse_latency(bad)
    for bad in ("2:0.1", "0.1", "0.1:x"):
        with pytest.raises(ConfigError, match="stalls"):
            parse_stalls(bad)


def test_a_rehearsal_on_the_twin_shows_the_section_v_gains_fail(tmp_path) -> None:
    from heli.realtime import SafetyError

    with pytest.raises(SafetyError, match="envelope.pitch"):
        rehearse(tmp_path, "t.helilog", 10.0, twin())
    assert load_log(tmp_path / "t.helilog").reason == "diverged"


def test_the_docs_table_is_current() -> None:
    from heli.design.rotor_step import step_table

    table = Path(__file__).parents[1] / "docs" / "twin" / "step-fit.md"
    assert table.read_text() == step_table(), "rerun python tools/twin_step.py"


def test_the_twin_presets_are_stable_on_the_twin() -> None:
    names = ("exp_b_proposed_twin", "exp_b_comparison_twin", "exp_c_no_compensation_twin")
    scenarios = [heli.preset(n).with_({"simulation.t_end": 16.0}) for n in names]
    for n, s in zip(names, scenarios):
        assert s.plant.rotor.model == "motor" and s.simulation.mode == "sampled", n
    out = _core.run_batch([json.dumps(s.to_dict()) for s in scenarios], trajectories=False, workers=2)
    for n, o in zip(names, out):
        assert not o["metrics"]["diverged"], n
    # ... where the V.B gains are not
    vb = heli.preset("exp_b_proposed_twin").with_({"controller.c1": 18.0, "controller.c2": 19.0,
                                                   "simulation.t_end": 3.0})
    assert _core.run_batch([json.dumps(vb.to_dict())])[0]["metrics"]["diverged"]


def _fake_outcome(metrics_of):
    """A quick plan's twin sets with synthetic metrics from ``metrics_of(set, label)``."""
    from heli.reproduce.judging.outcome import Outcome
    from heli.reproduce.planning.assemble import plan
    from heli.reproduce.running.store import Store

    p = plan(True)
    store = Store(p)
    for rid, run in p.runs.items():  # a run shared by sets (deduped) is judged as its first
        store.metrics[rid] = metrics_of(*run.members[0])
    return Outcome(out=Path("."), store=store, findings={}, findings_v={}, convergence=[], figures=[])


def _m(rms=None, t=None):
    if t is not None:
        return {"diverged": True, "t_diverged": t, "tracking_rms_post": [None, None]}
    return {"diverged": False, "tracking_rms_post": list(rms)}


def test_the_twin_section_judges_its_runs() -> None:
    from heli.reproduce.judging.twin import CLAIM
    from heli.reproduce.writing.twin import twin_section

    def metrics_of(s, label):
        if s == "twin_lag":  # tracks at 0, stable only at 20 ms, diverged at 0.16 s
            tau = float(label.split("tau=")[1])
            return _m((0.01, 0.01)) if tau == 0 else _m((0.05, 0.05)) if tau < 0.1 else _m(t=1.0)
        if s == "twin_gains":  # only c1 = 1, c2 = 0.5 is stable, and does not track
            return _m((0.05, 0.02)) if "c1=1,c2=0.5" in label else _m(t=2.0)
        if s == "twin":
            return _m((0.01, 0.01)) if "proposed" in label else _m(t=0.85)
        return _m(t=0.5) if s == "twin_measured" else _m((0.0, 0.0))

    text = "\n".join(twin_section(_fake_outcome(metrics_of)))
    assert f"| {CLAIM} |" in text and "**holds in part** | 1 of 6 controllers" in text
    assert "| proposed | 10.0 / 10.0 mrad | 50.0 / 50.0 mrad | diverged at 1.00 s | 0.02 s | 0 s |" in text
    # The quick grid's (18, 19, 1) point is the twin set's run: the proposed one tracks there.
    assert "| proposed | 2 of 4 | 1 of 4 | c1 = 18, c2 = 19, P x 1 | 10.0 / 10.0 mrad | 3.6% |" in text
    assert "| comparison | 1 of 4 | 0 of 4 | c1 = 1, c2 = 0.5, P x 1 | 50.0 / 20.0 mrad | 17.9% |" in text
    assert "**No setting of the sweep makes comparison, no compensation, proposed (measured form) track" in text
