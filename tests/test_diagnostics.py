"""Suspicious settings are warned about with heli's warning classes, and
progress goes through the ``heli`` logger, which only the command line
gives a handler."""

from __future__ import annotations

import logging
import subprocess
import sys
import warnings

import pytest

import heli
from heli.errors import HeliWarning, InertNetworkWarning, SuspiciousSettingWarning
from heli.run.networks import inert_by_construction
from heli.hardware import VirtualAero2
from heli.realtime import SafetyLimits, run

BASE = heli.preset("case_b_proposed")


def no_heli_warning(fn, *args, **kwargs):
    """``fn(*args, **kwargs)``, failing on any of heli's warnings."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", HeliWarning)
        return fn(*args, **kwargs)


def test_the_warnings_are_heli_warnings() -> None:
    assert issubclass(SuspiciousSettingWarning, HeliWarning) and issubclass(InertNetworkWarning, HeliWarning)
    assert heli.SuspiciousSettingWarning is SuspiciousSettingWarning


def test_a_run_that_ends_before_the_fault_is_warned_about_at_the_callers_line() -> None:
    with pytest.warns(SuspiciousSettingWarning, match=r"simulation.t_end = 0.2 s ends at or before "
                      r"fault.Tf = 10 s: the fault never happens") as record:
        heli.simulate(BASE.with_({"simulation.t_end": 0.2}))
    assert record[0].filename == __file__  # stacklevel: the user's call, not heli's
    # a fault inside the run, or no fault at all (lambda = 1), is fine
    no_heli_warning(heli.simulate, BASE.with_({"simulation.t_end": 0.2, "fault.Tf": 0.1}))
    no_heli_warning(heli.simulate, BASE.with_({"simulation.t_end": 0.2, "fault.lam": 1.0}))


def test_a_saturation_active_most_of_the_run_is_warned_about() -> None:
    short = {"simulation.t_end": 1.0, "fault.Tf": 0.5, "saturation.enabled": True}
    with pytest.warns(SuspiciousSettingWarning, match=r"the saturation clamps the command for \d+% / 100% "
                      r"of the run \(pitch / yaw, limit 10 / 10 V\)"):
        r = heli.simulate(BASE.with_({**short, "saturation.limit": 10.0}))
    assert r.status == "ok"
    no_heli_warning(heli.simulate, BASE.with_({**short, "saturation.enabled": False}))


def test_an_inert_network_is_warned_about_only_where_a_setting_could_change_it() -> None:
    short = {"simulation.t_end": 0.4, "fault.Tf": 0.2}
    # Section IV: the observer's model is the plant, so its network has nothing
    # to learn by construction: no warning (heli reproduce states it once)
    assert inert_by_construction(BASE) == {"observer"}
    no_heli_warning(heli.simulate, BASE.with_(short))
    # the measured form's observer assumes a nominal dead zone: the plant's, so still exact
    measured = heli.measured(BASE)
    assert inert_by_construction(measured) == {"observer"}
    assert inert_by_construction(measured.with_({"model_dead_zone.br": [1.2, 1.2]})) == set()
    # a controller network whose centres its inputs never reach: worth a warning
    with pytest.warns(InertNetworkWarning, match="the controller network is inert"):
        heli.simulate(BASE.with_({**short, "rbf.controller.width": 1e-3}))
    # a model that is not the plant leaves the observer something to learn
    mismatched = BASE.with_({**short, "model.Dpp": 0.01, "rbf.observer.width": 1e-3})
    assert inert_by_construction(mismatched) == set()
    with pytest.warns(InertNetworkWarning, match="the observer network is inert"):
        heli.simulate(mismatched)


def test_a_sweep_warns_once_about_its_runs_without_a_fault() -> None:
    base = BASE.with_({"simulation.t_end": 0.1, "fault.Tf": 0.05})
    with pytest.warns(SuspiciousSettingWarning, match=r"sweep: 2 of 3 runs end at or before their fault.Tf "
                      r"\(the first: run 1\)") as record:
        heli.run_sweep(base, {"fault.Tf": [0.05, 0.1, 0.5]}, progress=False)
    assert len([w for w in record if issubclass(w.category, SuspiciousSettingWarning)]) == 1


def test_a_realtime_run_shorter_than_the_fault_time_is_warned_about(tmp_path) -> None:
    s = heli.preset("exp_b_proposed")  # Tf = 10 s
    with pytest.warns(SuspiciousSettingWarning, match="the duration = 0.05 s ends at or before fault.Tf"):
        run(s, VirtualAero2(s), 0.05, 500.0, tmp_path / "r.helilog",
            safety=SafetyLimits.for_scenario(s, watchdog_s=1.0, overrun_budget=None))


def test_progress_goes_through_the_heli_logger(caplog) -> None:
    caplog.set_level(logging.INFO, logger="heli")
    heli.simulate(BASE.with_({"simulation.t_end": 0.2, "fault.Tf": 0.1}))
    records = [r for r in caplog.records if r.name == "heli.run.simulate"]
    assert records and records[0].levelno == logging.INFO
    assert "simulated case_b_proposed: 0.2 s of continuous" in records[0].getMessage()


def test_the_library_configures_no_handler_and_the_command_line_does(tmp_path) -> None:
    code = ("import logging, warnings; warnings.simplefilter('ignore'); import heli; "
            "heli.simulate(heli.preset('case_b_proposed').with_({'simulation.t_end': 0.1, 'fault.Tf': 0.05})); "
            "import heli.sweep, heli.realtime; "
            "print(len(logging.getLogger('heli').handlers), len(logging.getLogger().handlers))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0", "0"]
    BASE.with_({"simulation.t_end": 0.1, "fault.Tf": 0.05, "name": "tiny"}).save(tmp_path / "tiny.toml")
    cli = [sys.executable, "-W", "ignore", "-m", "heli.cli"]
    quiet = subprocess.run([*cli, "simulate", str(tmp_path / "tiny.toml")], capture_output=True, text=True)
    loud = subprocess.run([*cli, "simulate", str(tmp_path / "tiny.toml"), "-v"], capture_output=True, text=True)
    assert quiet.returncode == loud.returncode == 0, loud.stderr
    assert "INFO" not in quiet.stderr
    assert "heli: INFO: heli.run.simulate: simulated tiny: 0.1 s of continuous" in loud.stderr
    debug = subprocess.run([*cli, "-vv", "simulate", str(tmp_path / "tiny.toml")], capture_output=True, text=True)
    assert "heli: INFO: heli.run.simulate" in debug.stderr


def test_main_leaves_the_logger_as_it_found_it(tmp_path) -> None:
    from heli.cli import main

    logger = logging.getLogger("heli")
    before = (list(logger.handlers), logger.level)
    BASE.with_({"simulation.t_end": 0.1, "fault.Tf": 0.05, "name": "tiny"}).save(tmp_path / "tiny.toml")
    assert main(["-v", "simulate", str(tmp_path / "tiny.toml")]) == 0
    assert (list(logger.handlers), logger.level) == before
