"""Identifying a machine (docs/identification.md): the shipped recording of
a real Aero 2 identifies ``PlantParams.aero2_identified_twin`` again and
meets the issue's targets, in sample and out of sample; the identification
experiments run on the virtual Aero 2 give back the parameters they were
run with; the step metrics are right on closed forms; bad files are clear
errors. The fit of the 88.8 s recording takes about 7 s (a module fixture
shares it)."""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

import numpy as np
import pytest

import heli
import heli.identify as hi
from heli import ConfigError, FileError
from heli.cli import main
from heli.identify.metrics import liftoff, step_metrics
from heli.identify.parameters import get

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_identify")

#: The issue's targets on the whole recording.
PITCH_NRMSE, PERIOD, FINAL, LIFTOFF = 0.10, 0.05, 0.02, 0.1
ROTOR_TIMES, ROTOR_CURRENT = 0.05, 0.10
#: The round trip's tolerance on every free parameter.
ROUND_TRIP = 0.05
#: The shipped set is heli identify's output, rounded to 5 digits.
SHIPPED = 1e-4


@pytest.fixture(scope="module")
def recording() -> hi.Experiment:
    return hi.read_experiment("step_8V_pitch")


@pytest.fixture(scope="module")
def ident(recording) -> hi.Identification:
    return hi.fit([recording])


def test_the_recording_is_read_in_heli_s_frame(recording) -> None:
    p = recording.measured["pitch"]
    assert p[0] == pytest.approx(-0.8585) and p[-5000:].mean() == pytest.approx(-0.292, abs=2e-3)
    assert recording.yaw_locked and recording.speed_unit is None and recording.dt == pytest.approx(0.002)
    assert np.all(recording.u[:, 1] == 0) and np.all(recording.u[:, 0] == 8.0)
    assert any("never ran" in n for n in recording.notes)
    assert recording.plant == {"stops.lower": -0.8585, "stops.upper": 0.8585}


def test_the_identified_set_meets_the_targets(ident) -> None:
    f = ident.fits[0]
    m, p = f.metrics, f.predicted
    assert f.nrmse["pitch"] <= PITCH_NRMSE
    assert abs(p["period"] / m["period"] - 1) <= PERIOD
    assert abs(p["final"] - m["final"]) <= FINAL
    assert abs(p["liftoff"] - m["liftoff"]) <= LIFTOFF
    for key in ("rotor0_t63", "rotor0_t90"):
        assert abs(p[key] / m[key] - 1) <= ROTOR_TIMES, key
    assert abs(p["rotor0_final_current"] / m["rotor0_final_current"] - 1) <= ROTOR_CURRENT


def test_the_shipped_set_is_what_identify_gives(ident) -> None:
    shipped = heli.PlantParams.aero2_identified_twin()
    for name in ident.parameters:
        if name in hi.SENSOR_PARAMETERS:
            continue
        fitted, ours = get(name, ident.plant, ident.sensors), get(name, shipped, hi.Sensors())
        assert fitted == pytest.approx(ours, rel=SHIPPED), name
    assert shipped.pivot.KG == pytest.approx(shipped.m * shipped.G * shipped.l, rel=1e-3)


#: The fit on one BLAS thread, in a process of its own (OpenBLAS reads its
#: thread count at start): prints each fitted parameter as name=value.
_ONE_THREAD_FIT = """
import warnings; warnings.simplefilter("ignore")
import heli.identify as hi
from heli.identify.parameters import get
ident = hi.fit([hi.read_experiment("step_8V_pitch")])
print(" ".join(f"{n}={get(n, ident.plant, ident.sensors)!r}" for n in ident.parameters))
print("held=" + ",".join(sorted(ident.not_identifiable)))
"""


def test_the_fit_does_not_depend_on_the_blas_threads(ident) -> None:
    """OpenBLAS on one thread rounds differently from OpenBLAS on several; on
    this recording that alone once left pivot.Dq on its bound 0 (cost 41.3
    against 27.1, Kpp 0.15 % off). Fitted in a process with
    OPENBLAS_NUM_THREADS=1 (about 7 s), the twin is the shipped one. On a
    machine of one core the module's fit runs on one thread as well, and
    the two agree trivially; the shipped set still holds both."""
    import subprocess
    import sys

    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", _ONE_THREAD_FIT], env=env, capture_output=True, text=True,
                         timeout=300, check=True).stdout.split()
    held = out[-1].removeprefix("held=")
    values = dict(item.split("=") for item in out[:-1])
    assert held == "", held
    shipped = heli.PlantParams.aero2_identified_twin()
    for name in ident.parameters:
        fitted = float(values[name])
        assert fitted == pytest.approx(get(name, ident.plant, ident.sensors), rel=SHIPPED), name
        if name not in hi.SENSOR_PARAMETERS:
            assert fitted == pytest.approx(get(name, shipped, hi.Sensors()), rel=SHIPPED), name


class _Solution:
    """What _retry_from_inside reads of scipy's OptimizeResult."""

    def __init__(self, x, cost, active, nfev=5):
        self.x, self.cost, self.active_mask, self.nfev = np.array(x, float), cost, np.array(active), nfev


def test_a_parameter_left_on_its_bound_is_retried_from_inside() -> None:
    from heli.identify.stages import _retry_from_inside

    lower, upper = np.array([0.0, 0.0, 2.0]), np.array([np.inf, np.inf, 3.0])
    starts = []

    def solve(z, cost):
        starts.append(z.copy())
        return _Solution(z + 0.5, cost, [0, 0, 0], nfev=7)

    # the first parameter ended on its lower bound: moved to 1, the second
    # kept; the third is on a bound 1 lies outside of, so it stays
    first = _Solution([1e-12, 4.0, 2.0], 41.3, [-1, 0, -1])
    best = _retry_from_inside(lambda z: solve(z, 27.1), first, lower, upper)
    assert starts[0].tolist() == [1.0, 4.0, 2.0]
    assert best.cost == 27.1 and best.nfev == 5 + 7
    # a retry that does no better leaves the first solution, with both solves counted
    first = _Solution([1e-12, 4.0, 2.5], 20.0, [-1, 0, 0])
    best = _retry_from_inside(lambda z: solve(z, 27.1), first, lower, upper)
    assert best is first and best.nfev == 5 + 7
    # nothing on a bound: no second solve
    starts.clear()
    first = _Solution([0.5, 4.0, 2.5], 20.0, [0, 0, 0])
    assert _retry_from_inside(lambda z: solve(z, 1.0), first, lower, upper) is first and not starts


def test_a_parameter_the_data_never_move_is_held_and_said_to_be_on_its_bound(monkeypatch) -> None:
    """A residual that only Kpp moves: pivot.Dq starts on its bound 0, is
    retried from inside, moves nothing there either, and is held, the
    reason saying it ended on its bound."""
    import heli.identify.stages as stages

    monkeypatch.setattr(stages, "_residuals", lambda stage, p, s, e, w: np.array([p.Kpp * 100.0 - 0.75]))
    start = hi.start_plant()
    assert start.pivot.Dq == 0.0 and stages.bounds_of("pivot.Dq")[0] == 0.0
    plant, _, fit = stages.fit_stage("body", ["Kpp", "pivot.Dq"], start, hi.Sensors(), [])
    assert plant.Kpp == pytest.approx(0.0075, rel=1e-6)
    reason = "the data do not move it where the fit ends, on its bound, even from inside: held at its start"
    assert fit.not_identifiable == {"pivot.Dq": reason}
    assert plant.pivot.Dq == 0.0


def test_it_says_what_the_data_cannot_split(ident) -> None:
    # One step at one voltage: the thrust and the bias that holds the body on
    # its stop are identified only together (the lift-off time splits them).
    assert [(a, b) for a, b, _ in ident.combinations] == [("Kpp", "pivot.bias")]
    assert ident.not_identifiable == {}
    se = ident.parameters["pivot.KG"]
    assert se["stderr_effective"] > 10 * se["stderr"]  # correlated residuals: model error, not noise


@pytest.fixture(scope="module")
def held(recording):
    from heli.identify.report import holdout

    return holdout(hi.fit, recording)


def test_a_fit_on_the_first_30_s_predicts_the_rest(held) -> None:
    """Out of sample: fitted on 0-30 s, the 30-88.8 s it never saw."""
    assert held.nrmse_in <= PITCH_NRMSE
    assert held.rms_out < held.constant_rms  # better than holding the last level
    assert abs(held.final_error) <= FINAL


@pytest.fixture(scope="module")
def rotor_check(ident):
    other = hi.read_experiment("step_4V_rotor", mapping={"pitch": None})
    return hi.validate(ident.plant, other, ident.sensors)


def test_the_4v_rotor_recording_checks_the_rotor_out_of_sample(rotor_check) -> None:
    """A second recording of the same machine, never fitted: its steady state
    is predicted within the targets; its transient is too fast (a known
    shortfall of the model at low voltage, docs/identification.md)."""
    m, p = rotor_check.metrics, rotor_check.predicted
    assert abs(p["rotor0_final_current"] / m["rotor0_final_current"] - 1) <= ROTOR_CURRENT
    assert abs(p["rotor0_final_speed"] / m["rotor0_final_speed"] - 1) <= 0.05
    assert p["rotor0_t90"] < m["rotor0_t90"] * (1 - ROTOR_TIMES)  # the shortfall, stated


def test_the_docs_tables_are_current(ident, held, rotor_check, recording) -> None:
    from heli.identify.report import compare, markdown

    text = markdown(ident, held, rotor_check, compare(ident, recording))
    assert (Path(__file__).resolve().parents[1] / "docs" / "identification" / "fit.md").read_text() == text, \
        "run python tools/identification_report.py"


@pytest.fixture(scope="module")
def virtual_logs(tmp_path_factory) -> list[hi.Experiment]:
    """The step and PRBS experiments run on the virtual Aero 2 (quantised
    encoders, 0.1 mrad of noise) on the simulated clock, as heli run does."""
    from heli.hardware import VirtualAero2
    from heli.realtime import run
    from heli.realtime.simclock import SimulatedClock

    out = []
    for name in ("ident_step_rotor0", "ident_prbs_rotor0"):
        s, clock = heli.preset(name), SimulatedClock(tick=1e-6)  # reproducible under any load
        path = tmp_path_factory.mktemp("logs") / f"{name}.helilog"
        run(s, VirtualAero2(s, clock=clock.now, position_noise=1e-4), s.simulation.t_end, 500.0, path,
            clock=clock)
        out.append(hi.read_experiment(path))
    return out


def test_the_round_trip_on_the_virtual_aero2_recovers_every_parameter(virtual_logs) -> None:
    true = heli.preset("ident_step_rotor0").plant
    free = ["rotor.Rm", "rotor.J_prop", "rotor.slew", "rotor.c2", "Kpp", "Dpp", "pivot.KG", "pivot.bias",
            "pivot.Dq"]
    stops = {"stops.lower": true.stops.lower, "stops.upper": true.stops.upper}  # the measured travel
    ident = hi.fit(virtual_logs, free=free, fixed=stops)
    for name in free:
        assert get(name, ident.plant, ident.sensors) == pytest.approx(get(name, true, hi.Sensors()),
                                                                     rel=ROUND_TRIP), name
    assert ident.combinations == []  # the PRBS's several voltages split the thrust from the bias


def test_step_metrics_on_closed_forms() -> None:
    t = np.arange(0.0, 60.0, 0.002)
    zeta, wn, final = 0.05, 2 * math.pi / 6.0, -0.3
    wd = wn * math.sqrt(1 - zeta**2)
    x = final + (-0.8585 - final) * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    m = step_metrics(t, {"pitch": x}, 2 * math.pi / 2880)
    assert m["period"] == pytest.approx(2 * math.pi / wd, rel=2e-3)
    assert m["overshoot"] == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-2)
    tau = 0.2
    w = 100.0 * (1 - np.exp(-t / tau))
    m = step_metrics(t, {"speed": np.column_stack([w, np.full_like(w, np.nan)])})
    assert m["rotor0_t63"] == pytest.approx(-tau * math.log(0.37), rel=1e-3)
    assert m["rotor0_t90"] == pytest.approx(-tau * math.log(0.10), rel=1e-3)
    assert "rotor1_t63" not in m


def test_liftoff_waits_for_a_flickering_reading_to_leave() -> None:
    q = 0.01
    t = np.arange(0.0, 2.0, 0.01)
    truth = np.where(t < 1.0, 0.0, (t - 1.0) * 0.2)
    flicker = np.where((np.arange(len(t)) % 7 == 0) & (t < 1.0), q, 0.0)
    reading = np.round(truth / q) * q + flicker
    assert liftoff(t, reading, q) == pytest.approx(1.025, abs=0.02)
    assert liftoff(t, np.zeros_like(t), q) is None


def test_open_loop_gives_the_rotors_and_reports_a_blow_up() -> None:
    p = heli.PlantParams.aero2_identified_twin()
    u = np.tile([8.0, 0.0], (2000, 1))
    x, rotor = heli.open_loop(p, (-0.8585, 0, 0, 0), u, 1e-3, rotor_outputs=True)
    assert x.shape == (2001, 4) and rotor["speed"].shape == rotor["current"].shape == (2001, 2)
    assert rotor["speed"][-1, 0] > 150 and rotor["current"][0, 0] == 0.0
    with pytest.raises(ConfigError, match="x0 must be finite"):
        heli.open_loop(p, (math.nan, 0, 0, 0), u, 1e-3)
    with pytest.raises(heli.DivergedError, match="non-finite"):
        heli.open_loop(heli.PlantParams.paper(), (0, 0, 0, 0), np.tile([1e300, 0.0], (50, 1)), 1e-3)
    with pytest.raises(TypeError, match="PlantParams"):
        heli.open_loop({"m": 1.0}, (0, 0, 0, 0), u, 1e-3)


#: The columns of the aero2-csv format (the shipped recordings').
AERO2_COLUMNS = "time,m0_voltage,m1_voltage,m0_current,m1_current,pitch,yaw,x_acc,z_acc,m0_speed,m1_speed"


def _csv(tmp_path: Path, rows: list[str], header: str = AERO2_COLUMNS, name: str = "e") -> Path:
    path = tmp_path / f"{name}.csv"
    path.write_text("# made by a test\n" + header + "\n" + "\n".join(rows) + "\n")
    return path


def test_bad_experiment_files_are_clear_errors(tmp_path) -> None:
    steps = [f"{k * 0.002},8,0,0.1,0,{-(k > 50) * 1e-3 * k},0,0,9.8,{k},0" for k in range(200)]
    ok = _csv(tmp_path, steps, name="ok")
    assert hi.read_experiment(ok).measured.keys() == {"pitch", "yaw", "speed", "current"}
    with pytest.raises(FileError, match=r"missing columns \['m0_voltage'\]"):
        hi.read_experiment(_csv(tmp_path, steps, AERO2_COLUMNS.replace("m0_voltage", "volts")))
    nan = steps[:10] + ["0.02,8,0,nan,0,0,0,0,9.8,1,0"] + steps[11:]
    with pytest.raises(FileError, match="not a number at data row 10"):
        hi.read_experiment(_csv(tmp_path, nan))
    with pytest.raises(FileError, match="not an experiment CSV"):
        hi.read_experiment(_csv(tmp_path, [",".join("abcdefghijk")] * 5))
    still = [f"{k * 0.002},0,0,0,0,0,0,0,9.8,0,0" for k in range(200)]
    with pytest.raises(ConfigError, match="nothing to identify"):
        hi.fit([hi.read_experiment(_csv(tmp_path, still))])
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    with pytest.raises(FileError, match="a FIFO"):
        hi.read_experiment(fifo)
    (tmp_path / "x.helilog").write_bytes(b"not a log at all")
    with pytest.raises(FileError):
        hi.read_experiment(tmp_path / "x.helilog")
    with pytest.raises(ConfigError, match="did you mean 'pivot.KG'"):
        hi.fit([hi.read_experiment(ok)], free=["pivot.kg"])


def test_the_command_writes_a_twin_and_validates_it(tmp_path, capsys) -> None:
    twin = tmp_path / "twin.toml"
    assert main(["identify", "step_8V_pitch", "--out", str(twin)]) == 0
    out = capsys.readouterr().out
    assert "identified only in combination" in out and "NRMSE pitch" in out
    plant = heli.load_scenario(twin).plant
    assert plant.pivot.KG == pytest.approx(heli.PlantParams.aero2_identified().pivot.KG, rel=SHIPPED)
    assert (tmp_path / "twin.identification.json").exists()
    assert main(["identify", "--validate", "step_4V_rotor", "--map", "pitch=none", "--params", str(twin)]) == 0
    assert "rotor0_final_current" in capsys.readouterr().out
    assert main(["identify", "step_8V_pitch"]) == 2
    assert "--out" in capsys.readouterr().err


def test_the_experiment_presets_run_and_warn_of_nothing() -> None:
    for name in ("ident_step_rotor0", "ident_free_decay", "ident_prbs_rotor0", "ident_chirp_rotor0",
                 "ident_step_rotor1"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            r = heli.simulate(heli.preset(name).with_({"simulation.t_end": 5.0}))
        assert r.status == "ok", name
