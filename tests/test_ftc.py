"""The lag-aware fault-tolerant controllers (docs/ftc-machine.md): the Rust
port against the project's numpy prototype (tests/ftc_reference.py) on short
closed loops, the stored LQ designs against a fresh design and against the
prototype's, the issue's targets on the twin and the identified twin, the
rules that keep them to the sampled mode and a model with its rotors, and
both controllers in the real-time loop on the virtual Aero 2 at 500 Hz and
1 kHz on a simulated clock."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import heli
from heli.design.ftlqr import design_ftlqr, design_model, with_ftlqr
from heli.errors import ConfigError
from heli.hardware import VirtualAero2
from heli.realtime import load_log, run
from heli.realtime.simclock import SimulatedClock
from heli.reproduce.running.machine import machine_measures

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

import ftc_reference as ref  # noqa: E402

TWIN = ("exp_b_ftc_twin", "exp_b_ftlqr_twin")
IDENTIFIED = ("exp_b_ftc_identified", "exp_b_ftlqr_identified")

#: The agreement runs: 4 s with the fault at 3 s and the calibration window
#: [0.3, 2.5] s, so that they cross the calibration's solve, the sensor's step
#: and its ratio; RK4 sub-steps of 0.5 ms on both sides (the prototype's own).
SHORT = {"simulation.t_end": 4.0, "fault.Tf": 3.0, "ftc.estimator.t_cal1": 2.5, "simulation.dt": 5e-4}

#: Relative agreement (max |rust - prototype| per column over max |prototype|)
#: of the states x, x_hat, y_f and lambda_hat. Both sides take the same
#: discrete steps in double precision; they differ by round-off (B^-1 in
#: closed form against numpy's inverse, the zero-order hold by a Taylor series
#: against scipy's Pade, summation order), which the loop carries without
#: growth: measured 4e-14 (ftc) and 1e-12 (ftlqr) on 18 Dec 2026. The
#: encoders' rounding could amplify a difference only if a reading fell
#: within 1e-12 of a rounding boundary (a chance of about 1e-9 per sample).
#: 1e-9 leaves a margin of 1000; the smallest change the check must see
#: (k3 = 1.7 -> 1.69) moves x by 1e-4.
RTOL_STATE = 1e-9
#: u and u_applied: the state through gains of up to ~70 V/rad; measured
#: 3e-13 (ftc), 7e-12 (ftlqr).
RTOL_CONTROL = 1e-8
RTOLS = {"x": RTOL_STATE, "x_hat": RTOL_STATE, "y_f": RTOL_STATE, "lambda_hat": RTOL_STATE,
         "u": RTOL_CONTROL, "u_applied": RTOL_CONTROL}


def _disagreement(rust: heli.Result, proto: dict[str, np.ndarray]) -> dict[str, float]:
    """max |rust - prototype| over max |prototype|, per signal (worst column)."""
    out = {}
    for name in RTOLS:
        a, b = np.asarray(getattr(rust, name)), proto[name]
        assert a.shape == b.shape, name
        scale = np.maximum(np.abs(b).max(axis=0), 1e-12)
        out[name] = float(np.max(np.abs(a - b).max(axis=0) / scale))
    return out


@pytest.mark.parametrize("name", TWIN)
def test_the_port_agrees_with_the_prototype(name) -> None:
    # ~2 s (ftc) and ~4 s (ftlqr) of numpy: the prototype's per-sample code.
    s = heli.preset(name).with_(SHORT)
    r = heli.simulate(s)
    assert not r.diverged
    proto = ref.run_closed_loop(s.to_dict())
    worst = _disagreement(r, proto)
    assert all(worst[k] <= RTOLS[k] for k in RTOLS), worst
    # the run crossed what it should: the calibration's solve, the sensor's step
    assert np.all(np.abs(proto["lambda_channels"][-1] - 0.7) < 0.05)


def test_the_comparison_can_fail() -> None:
    s = heli.preset("exp_b_ftc_twin").with_({**SHORT, "simulation.t_end": 1.0})
    r = heli.simulate(s)
    proto = ref.run_closed_loop(s.with_({"ftc.k3": 1.69}).to_dict())
    assert _disagreement(r, proto)["x"] > 1e3 * RTOL_STATE


#: The stored designs are heli.design.ftlqr's to 10 significant digits; an
#: entry is compared against its column's largest (the Kalman gain's entries
#: span 1e-21 to 1, and its smallest ones are set by the Riccati solver's
#: round-off, not by the design).
STORED_RTOL = 1e-8


def _same_design(stored, designed) -> bool:
    stored, designed = np.asarray(stored), np.asarray(designed)
    scale = np.abs(designed).max(axis=0)
    return bool(np.all(np.abs(stored - designed) <= STORED_RTOL * scale))


@pytest.mark.parametrize("name", ("exp_b_ftlqr_twin", "exp_b_ftlqr_identified"))
def test_the_stored_designs_are_the_designs(name) -> None:
    s = heli.preset(name)
    d = design_ftlqr(s)
    for stored, designed in ((s.ftlqr.k, d.K), (s.ftlqr.ki, d.Ki), (s.ftlqr.kalman, d.L)):
        assert _same_design(stored, designed), name
    assert np.max(np.abs(d.poles)) < 1.0 and np.max(np.abs(d.filter_poles)) < 1.0
    assert np.max(np.diag(d.K[:, 4:6])) == pytest.approx(s.ftlqr.kf_target, rel=1e-6)
    # the design's constants change it: the check above can fail
    assert not _same_design(s.ftlqr.k, design_ftlqr(s.with_({"ftlqr.bw_factor": 0.5})).K)


def test_the_designs_are_the_prototypes() -> None:
    s = heli.preset("exp_b_ftlqr_twin")
    m = ref.model_of(s.to_dict())
    proto = ref.controller_of(s.to_dict(), m)
    mine = design_ftlqr(s)
    fresh = ref.lqi_design(m, amp=tuple(s.reference.amplitude), resolution=tuple(s.sensor.resolution),
                           enc_noise=s.sensor.noise[0])
    assert _same_design(fresh["K"], mine.K) and _same_design(fresh["Ki"], mine.Ki)
    assert _same_design(fresh["L"], mine.L)
    assert proto.D["overdrive"] == pytest.approx(mine.i_od, rel=1e-9)
    # the backstepping controller's closed-form gains, from the core
    g = ref.backstepping_gains(m)
    assert design_model(s)["gains"] == pytest.approx([g["c1"], g["c2"], g["c3"], g["wo"]], rel=1e-12)


#: The issue's targets (docs/ftc-machine.md): tracking RMS over [Tf + 1 s,
#: end] within 2 % of the amplitude per channel, lambda_hat within 2 % of 0.7
#: within 2 s of Tf, |theta| < 0.86 rad, |u| <= 24 V, the current inside
#: the amplifier's 2 A.
TRACK_FRACTION, SETTLE_S, PITCH_LIMIT, U_LIMIT, I_LIMIT = 0.02, 2.0, 0.86, 24.0, 2.0


@pytest.mark.parametrize("name", TWIN + IDENTIFIED)
def test_the_targets_on_the_twins(name) -> None:
    s = heli.preset(name)
    r = heli.simulate(s)
    m = machine_measures(r)
    assert not r.diverged, r.divergence
    amp = np.asarray(s.reference.amplitude)
    assert np.all(np.asarray(m.rms_settled) <= TRACK_FRACTION * amp), m
    assert r.metrics["lambda_settle_time"] <= SETTLE_S
    assert m.peak_theta < PITCH_LIMIT and m.peak_u <= U_LIMIT
    assert m.peak_current is not None and m.peak_current < I_LIMIT


def test_they_are_sampled_designs_on_a_model_with_rotors() -> None:
    s = heli.preset("exp_b_ftc_twin")
    with pytest.raises(ConfigError) as e:
        s.with_({"simulation.mode": "continuous"})
    assert e.value.field == "simulation.mode"
    with pytest.raises(ConfigError) as e:
        s.with_({"model.rotor.model": "off"})
    assert e.value.field == "model.rotor.model"
    with pytest.raises(ConfigError) as e:
        heli.preset("exp_b_ftlqr_twin").with_({"simulation.sample_rate": 1000.0})
    assert e.value.field == "ftlqr.sample_rate"
    fast = with_ftlqr(heli.preset("exp_b_ftlqr_twin"), sample_rate=1000.0)
    assert fast.ftlqr.sample_rate == fast.simulation.sample_rate == 1000.0
    # the other controllers keep a model without rotor states
    with pytest.raises(ConfigError, match="must be \"off\""):
        heli.preset("exp_b_proposed_twin").with_({"model": heli.PlantParams.aero2_twin()})


def test_the_controller_reads_the_tachometers_or_estimates_them() -> None:
    c = heli.controller(heli.preset("exp_b_ftc_twin"))
    with_speeds = [c.step(0.002 * k, (0.0, 0.0), rotor_speeds=(10.0, -5.0)) for k in range(5)]
    c.reset()
    estimated = [c.step(0.002 * k, (0.0, 0.0)) for k in range(5)]
    assert with_speeds != estimated  # the speeds are read, and the estimate stands in for them
    assert c.state()["lambda_hat_channels"] == [1.0, 1.0]


def _rehearse(s: heli.Scenario, rate: float, duration: float, tmp_path: Path):
    clock = SimulatedClock(tick=1e-6)  # the same run under any load
    v = VirtualAero2(s, clock=clock.now, position_noise=1e-4, seed=3)
    report = run(s, v, duration, rate, tmp_path / f"r{rate:g}.helilog", clock=clock, handle_signals=False)
    return report, load_log(tmp_path / f"r{rate:g}.helilog")


#: The rehearsals run the presets to Tf + 4 s (the calibration, the fault and
#: 3 s after its transient): 0.5-1 s of wall time each on the simulated clock.
REHEARSAL_S = 14.0


@pytest.mark.parametrize("name", TWIN)
@pytest.mark.parametrize("rate", (500.0, 1000.0))
def test_both_run_in_the_realtime_loop(name, rate, tmp_path) -> None:
    s = heli.preset(name)
    if s.controller.kind == "ftlqr" and rate != s.ftlqr.sample_rate:
        with pytest.raises(ConfigError, match="ftlqr.sample_rate"):
            _rehearse(s, rate, 0.1, tmp_path)
        s = with_ftlqr(s, sample_rate=rate)
    report, log = _rehearse(s, rate, REHEARSAL_S, tmp_path)
    assert report.reason == "completed" and report.truth_source is None
    after = log.t >= s.fault.Tf + 1.0
    amp = np.asarray(s.reference.amplitude)
    assert np.all(np.sqrt(np.mean(log.tracking_error[after] ** 2, axis=0)) <= TRACK_FRACTION * amp)
    assert log.lambda_hat[-1] == pytest.approx(0.7, rel=0.02)
    assert np.isfinite(log.signals["rotor_speed_0"]).all()
