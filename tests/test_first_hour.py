"""A new user's first hour (issue 28): the hardware backend without its SDK,
the exit statuses, warnings as one line in heli's words, progress only when
asked, and did-you-mean for sweep plot columns."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import heli
from heli.cli import EXIT_STATUSES, main, show_warning
from heli.errors import ConfigError, HardwareError, HeliError, MissingDependencyError, SuspiciousSettingWarning
from heli.sweep import sweep

ROOT = Path(__file__).resolve().parent.parent
TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


def _heli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``heli`` in a fresh interpreter without the Quanser test double on its path."""
    return subprocess.run([sys.executable, "-c", "import sys; from heli.cli import main; sys.exit(main())", *args],
                          check=False, capture_output=True, text=True, cwd=cwd, timeout=300)


def _no_quanser() -> None:
    try:
        import quanser.hardware  # noqa: F401
    except ImportError:
        return
    pytest.skip("Quanser's library is importable here")


def test_quanser_without_its_library_is_a_missing_dependency_before_any_write(tmp_path) -> None:
    _no_quanser()
    log = tmp_path / "q.helilog"
    out = _heli("run", "exp_b_proposed", "--backend", "quanser", "--duration", "0.1", "--log", str(log))
    assert out.returncode == 2, out.stderr
    assert out.stderr.startswith("heli: error: the Quanser Aero 2 backend needs Quanser's Python API")
    assert "SAFE STOP" not in out.stderr + out.stdout and len(out.stderr.strip().splitlines()) == 1
    assert not log.exists() and list(tmp_path.iterdir()) == []


def test_quanser_without_its_library_from_python(tmp_path) -> None:
    _no_quanser()
    from heli.hardware import QuanserAero2
    from heli.realtime import run

    board = QuanserAero2("0")
    with pytest.raises(MissingDependencyError, match="quanser.hardware") as e:
        board.check_dependencies()
    assert isinstance(e.value, HeliError) and isinstance(e.value, ImportError)
    assert e.value.module == "quanser.hardware" and e.value.extra is None
    with pytest.raises(MissingDependencyError):
        run(heli.preset("exp_b_proposed"), board, 0.1, 500.0, tmp_path / "q.helilog")
    assert not (tmp_path / "q.helilog").exists() and not board.is_open


def test_a_backend_whose_open_fails_is_never_written_and_one_half_open_is_made_safe(tmp_path) -> None:
    """The safety rule, both ways: a board never opened drives nothing (no
    write, no SafeStopError); a board open when its start-up fails gets the
    full safe stop."""
    from heli.hardware import VirtualAero2
    from heli.realtime import SafetyLimits, load_log, run
    from heli.realtime.safety import safe_stop

    s = heli.preset("exp_b_proposed").with_({"fault.Tf": 0.05})
    limits = SafetyLimits.for_scenario(s, watchdog_s=1.0)

    class Unopenable(VirtualAero2):
        def open(self, rate_hz, watchdog_s):
            raise HardwareError("no such board")

    class HalfOpen(VirtualAero2):
        def open(self, rate_hz, watchdog_s):
            super().open(rate_hz, watchdog_s)
            raise HardwareError("failed after opening")

    never = Unopenable(s)
    with pytest.raises(HardwareError, match="no such board"):
        run(s, never, 0.1, 500.0, tmp_path / "a.helilog", safety=limits)
    assert not never.writes and not never.enables and not never.leds
    assert load_log(tmp_path / "a.helilog").end["stop"]["watchdog"] == "not armed"
    assert safe_stop(VirtualAero2(s)).outputs_safe and not VirtualAero2(s).is_open

    half = HalfOpen(s)
    with pytest.raises(HardwareError, match="failed after opening"):
        run(s, half, 0.1, 500.0, tmp_path / "b.helilog", safety=limits)
    assert half.last_write == (0.0, 0.0) and half.last_enable is False and half.events[-1][1] == "close"
    assert load_log(tmp_path / "b.helilog").end["stop"]["watchdog"] == "stopped"


def test_every_exit_status_is_documented() -> None:
    codes = [code for code, _ in EXIT_STATUSES]
    assert codes[:4] == [0, 1, 2, 3] and {130, 141, 143} <= set(codes)
    cli_page = (ROOT / "docs" / "cli.md").read_text()
    realtime = (ROOT / "docs" / "realtime.md").read_text()
    for code, meaning in EXIT_STATUSES:
        assert f"| {code} | {meaning} |" in cli_page
    for code in (0, 2, 3, 130, 143):
        assert str(code) in realtime.split("## The loop")[0]
    out = _heli("--help")
    assert "exit status: 0 = done" in " ".join(out.stdout.split())


def test_a_negative_seed_is_a_one_line_error(tmp_path) -> None:
    out = _heli("run", "exp_b_proposed", "--seed", "-1", "--duration", "0.1", "--log", str(tmp_path / "s.helilog"))
    assert out.returncode == 2
    assert out.stderr.strip() == "heli: error: seed must be an integer >= 0, got -1"
    assert list(tmp_path.iterdir()) == []


def test_warnings_are_one_line_in_heli_words(tmp_path) -> None:
    (tmp_path / "short.toml").write_text('name = "short"\n[simulation]\nt_end = 0.2\n')
    out = _heli("simulate", str(tmp_path / "short.toml"))
    assert out.returncode == 0
    lines = out.stderr.strip().splitlines()
    assert lines == [("heli: warning: SuspiciousSettingWarning: short: simulation.t_end = 0.2 s ends at or "
                      "before fault.Tf = 10 s: the fault never happens")], out.stderr
    assert ".py" not in out.stderr


def test_the_warning_handler_is_the_command_lines_only(capsys) -> None:
    before = warnings.showwarning
    assert main(["scenarios"]) == 0
    assert warnings.showwarning is before  # restored when the command ends
    show_warning(SuspiciousSettingWarning("two\n   lines"), SuspiciousSettingWarning, "/x/heli/y.py", 3)
    assert capsys.readouterr().err == "heli: warning: SuspiciousSettingWarning: two lines\n"


def test_simulate_plot_without_out_fails_before_the_run(monkeypatch) -> None:
    import importlib

    sim = importlib.import_module("heli.run.simulate")
    monkeypatch.setattr(sim, "simulate", lambda *a, **k: pytest.fail("the run was made"))
    assert main(["simulate", "case_1_1", "--plot"]) == 2


@pytest.fixture(scope="module")
def frame():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sweep(heli.preset("case_1_1").with_(TINY), {"observer.r1": [0.5, 0.7]})


@pytest.mark.parametrize(("typo", "meant"), [("tracking_rms_pst_0", "tracking_rms_post_0"),
                                             ("Lambda_hat_final", "lambda_hat_final"),
                                             ("observer.r2", "observer.r1")])
def test_plot_sweep_columns_have_did_you_mean(frame, tmp_path, typo, meant) -> None:
    from heli.sweep.plots import plot_sweep

    with pytest.raises(ConfigError, match=f"no column '{typo}' in the results; did you mean '{meant}'"):
        plot_sweep(frame, tmp_path / "f.png", hist=typo) if "." not in typo else \
            plot_sweep(frame, tmp_path / "f.png", x=typo, y="observer.r1", metric="peak_u_0")


def test_progress_only_when_asked(frame, capsys, monkeypatch) -> None:
    import tqdm.auto

    shown = []
    real = tqdm.auto.tqdm
    monkeypatch.setattr(tqdm.auto, "tqdm", lambda *a, **k: shown.append(k) or real(*a, **k))
    base = heli.preset("case_1_1").with_(TINY)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep(base, {"observer.r1": [0.5]})
        assert not shown and capsys.readouterr().err == ""
        sweep(base, {"observer.r1": [0.5]}, progress=True)
    assert len(shown) == 1 and "sweep" in capsys.readouterr().err


def test_the_sweep_command_shows_progress_with_v_only(tmp_path) -> None:
    heli.preset("case_1_1").with_(TINY).save(tmp_path / "base.toml")
    (tmp_path / "spec.toml").write_text('base = "base.toml"\n[vary]\n"observer.r1" = [0.5, 0.6]\n')
    quiet = _heli("sweep", "spec.toml", "--out", "a.parquet", cwd=tmp_path)
    loud = _heli("sweep", "spec.toml", "--out", "b.parquet", "-v", cwd=tmp_path)
    assert quiet.returncode == loud.returncode == 0, quiet.stderr + loud.stderr
    assert "run/s" not in quiet.stderr and "%" not in quiet.stderr
    assert "2/2" in loud.stderr
