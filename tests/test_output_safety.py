"""Outputs are safe under bad names: nothing is written outside the output
directory."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd
import pytest

import heli
import heli.sweep as hs
from heli import ConfigError, FileError
from heli.cli import main
from heli.paths import inside

#: Runs of a few tens of milliseconds: nothing here depends on the horizon.
TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


def listing(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


# -- 2. nothing outside the output directory ---------------------------------------------------

UNSAFE_NAMES = ["../victim/data", "/tmp/victim/data", "a/b", "..", ".hidden", "-rf", "two words",
                "x" * 129, "back\\slash", "nul\0", "tab\t"]


@pytest.mark.parametrize("name", UNSAFE_NAMES)
def test_a_scenario_name_must_be_a_safe_file_name(name) -> None:
    with pytest.raises(ConfigError) as e:
        heli.preset("case_b_proposed").with_({"name": name})
    assert e.value.field == "name" and e.value.value == name
    assert repr(name) in str(e.value) and "safe file name" in str(e.value)


def test_every_preset_and_reproduce_run_name_is_safe() -> None:
    from heli.paths import is_safe_name
    from heli.reproduce import plan

    names = heli.presets() + [run.scenario.name for run in plan(quick=True).runs.values()]
    assert all(is_safe_name(n) for n in names)
    assert heli.Scenario().name == "" and heli.Scenario(name="a1_b-c.d,e=f+g").name == "a1_b-c.d,e=f+g"


@pytest.fixture
def victim(tmp_path, monkeypatch) -> Path:
    """A directory beside the working one that no command may write into."""
    (tmp_path / "work").mkdir()
    (tmp_path / "victim").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    return tmp_path / "victim"


def _unsafe_toml(name: str, scenario: heli.Scenario) -> str:
    """A scenario file named ``name`` (written by hand: Scenario refuses it)."""
    scenario.save("ok.toml")
    body = Path("ok.toml").read_text().replace(f'name = "{scenario.name}"', f'name = "{name}"', 1)
    Path("rel.toml").write_text(body)
    return "rel.toml"


@pytest.mark.parametrize("how", ["relative", "absolute"])
def test_heli_simulate_writes_nothing_outside_out(victim, capsys, how) -> None:
    name = "../victim/data" if how == "relative" else str(victim / "data")
    spec = _unsafe_toml(name, heli.preset("case_b_proposed").with_(TINY))
    assert main(["simulate", spec, "--out", "results"]) == 2
    assert "name must be a safe file name" in capsys.readouterr().err
    assert listing(victim) == [] and not Path("results").exists()


def test_heli_run_default_log_name_stays_here(victim, capsys) -> None:
    spec = _unsafe_toml("../victim/run", heli.preset("exp_b_proposed"))
    assert main(["run", spec, "--duration", "0.05", "--watchdog", "5", "--no-overrun-budget",
                 "--quiet"]) == 2
    assert "name must be a safe file name" in capsys.readouterr().err
    assert listing(victim) == []


def test_inside_keeps_a_path_in_its_directory(tmp_path) -> None:
    (tmp_path / "out").mkdir()
    assert inside(tmp_path / "out", "case.npz") == tmp_path / "out" / "case.npz"
    os.symlink(tmp_path, tmp_path / "out" / "link")
    for name in ("../case.npz", "/etc/passwd", "link/case.npz", ".", "a/../../b"):
        with pytest.raises(FileError, match="not inside the output directory"):
            inside(tmp_path / "out", name)


def test_plot_sweep_default_figure_stays_beside_the_results(tmp_path, capsys) -> None:
    results = tmp_path / "r.parquet"
    hs.save(pd.DataFrame({"status": ["ok"], "m": [1.0]}), results)
    assert main(["plot-sweep", str(results), "--hist", "../../../escaped"]) == 2
    assert "not inside the output directory" in capsys.readouterr().err
