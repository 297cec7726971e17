"""The ``heli`` command line."""

from __future__ import annotations

import json
import subprocess
import sys

import heli


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "heli.cli", *args], capture_output=True, text=True)


def test_version_and_scenarios() -> None:
    out = run("--version")
    assert out.returncode == 0 and heli.__version__ in out.stdout
    out = run("scenarios")
    assert out.returncode == 0
    assert [line.split()[0] for line in out.stdout.splitlines()] == heli.presets()


def test_simulate_a_scenario_file_with_plot(tmp_path) -> None:
    s = heli.preset("case_b_proposed").with_({"fault.Tf": 0.5, "simulation.t_end": 1.0, "name": "short"})
    s.save(tmp_path / "short.toml")
    out = run("simulate", str(tmp_path / "short.toml"), "--out", str(tmp_path / "o"), "--plot")
    assert out.returncode == 0, out.stderr
    assert "tracking RMS" in out.stdout
    metrics = json.loads((tmp_path / "o" / "short.metrics.json").read_text())
    assert metrics["diverged"] is False
    assert (tmp_path / "o" / "short.png").stat().st_size > 10_000
    assert heli.load_scenario(tmp_path / "o" / "short.toml") == s


def test_bad_input_is_a_clear_error(tmp_path) -> None:
    out = run("simulate", "no_such_case")
    assert out.returncode == 2 and "neither a preset" in out.stderr
    (tmp_path / "bad.toml").write_text("[observer]\nP11 = -5\n")
    out = run("simulate", str(tmp_path / "bad.toml"))
    assert out.returncode == 2 and "observer.P11 must be > 0, got -5" in out.stderr
