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


# -- misuse (issue 29, item 10) ------------------------------------------------------------------

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("heli: error: ") and "Traceback" not in err, err
    return lines[0]


def test_a_reader_that_closes_early_ends_heli_quietly() -> None:
    """``heli scenarios | head -1``: exit 141 (a Unix tool killed by SIGPIPE), nothing on stderr."""
    p = subprocess.Popen([sys.executable, "-m", "heli.cli", "scenarios"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    assert p.stdout.readline().split()[0] == heli.presets()[0].encode()
    p.stdout.close()
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(30) == 141 and err == "", err


def test_a_name_that_is_both_a_preset_and_a_file_must_be_chosen(tmp_path, capsys, monkeypatch) -> None:
    from heli.cli import main

    monkeypatch.chdir(tmp_path)
    heli.preset("case_b_proposed").with_({**TINY, "name": "mine"}).save(tmp_path / "case_b_proposed")
    assert main(["simulate", "case_b_proposed"]) == 2
    err = _one_error_line(capsys.readouterr().err)
    assert "./case_b_proposed" in err and "preset:case_b_proposed" in err
    assert main(["simulate", "./case_b_proposed"]) == 0 and "mine:" in capsys.readouterr().out
    (tmp_path / "case_b_proposed").write_text("not = [a scenario")  # the preset never reads it
    from heli.config.presets import scenario_of

    assert scenario_of("preset:case_b_proposed") == heli.preset("case_b_proposed")


def test_a_sweep_spec_base_is_chosen_the_same_way(tmp_path) -> None:
    from heli.errors import ConfigError

    heli.preset("case_b_proposed").with_({**TINY, "name": "mine"}).save(tmp_path / "case_b_proposed")
    spec = tmp_path / "spec.toml"
    spec.write_text('base = "case_b_proposed"\n[vary]\n"observer.r1" = [0.8]\n')
    try:
        heli.sweep.load_spec(spec)
        raise AssertionError("an ambiguous base loaded")
    except ConfigError as e:
        assert e.field == "base" and "./case_b_proposed" in str(e) and str(spec) in str(e)
    spec.write_text('base = "./case_b_proposed"\n[vary]\n"observer.r1" = [0.8]\n')
    assert heli.sweep.load_spec(spec).base.name == "mine"


def test_log_export_never_replaces_a_log_unasked(tmp_path, capsys) -> None:
    from heli.cli import main
    from heli.hardware import VirtualAero2
    from heli.realtime import run
    from heli.realtime.simclock import SimulatedClock

    s = heli.preset("exp_b_proposed")
    logs = []
    for name in ("a", "b"):
        clock = SimulatedClock()
        run(s, VirtualAero2(s, clock=clock.now), 0.05, 500.0, tmp_path / f"{name}.helilog", clock=clock)
        logs.append(tmp_path / f"{name}.helilog")
    a, b = logs
    before = b.read_bytes()
    assert main(["log", "export", str(a), "--to", "parquet", "--out", str(b)]) == 2
    assert "--force" in _one_error_line(capsys.readouterr().err) and b.read_bytes() == before
    assert main(["log", "export", str(a), "--to", "csv", "--out", str(b), "--force"]) == 0
    assert b.read_bytes() != before
    (tmp_path / "c.parquet").write_bytes(b"an older export")
    assert main(["log", "export", str(a), "--to", "parquet", "--out", str(tmp_path / "c.parquet")]) == 0


def test_a_bad_scheduler_address_is_a_clear_error(tmp_path) -> None:
    heli.preset("case_b_proposed").with_(TINY).save(tmp_path / "base.toml")
    (tmp_path / "spec.toml").write_text('base = "base.toml"\n[vary]\n"observer.r1" = [0.8]\n')
    for address in ("garbage", "tcp://[::1", "", "tcp://host:port"):
        out = run("sweep", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "r.parquet"),
                  "--scheduler", address)
        assert out.returncode == 2 and "--scheduler" in _one_error_line(out.stderr), out.stderr
