"""A missing optional dependency is a MissingDependencyError (a HeliError
and an ImportError) that names the module and the extra to install, raised
before any simulation runs."""

from __future__ import annotations

import sys

import pytest

import heli
from heli.cli import main
from heli.errors import HeliError, MissingDependencyError

BASE = heli.preset("case_b_proposed").with_({"simulation.t_end": 0.1, "fault.Tf": 0.05})


@pytest.fixture
def no_runs(monkeypatch) -> list:
    """Every chunk a sweep would run is recorded here instead of run."""
    calls: list = []
    monkeypatch.setattr("heli.sweep.runner.run_chunk", lambda *a, **k: calls.append(a) or [])
    return calls


def missing(monkeypatch, *modules: str) -> None:
    for name in modules:
        monkeypatch.setitem(sys.modules, name, None)  # `import name` now raises ImportError


def test_the_error_names_the_extra_and_is_a_heli_error_and_an_import_error() -> None:
    assert issubclass(MissingDependencyError, HeliError) and issubclass(MissingDependencyError, ImportError)


@pytest.mark.parametrize("module, keep", [("pandas", "metrics"), ("xarray", "trajectories")])
def test_a_sweep_without_its_tables_fails_before_running(monkeypatch, no_runs, module, keep) -> None:
    missing(monkeypatch, module)
    with pytest.raises(MissingDependencyError) as e:
        heli.run_sweep(BASE, {"observer.r1": [0.1, 0.8]}, keep=keep, progress=False)
    assert e.value.module == module and e.value.extra == "sweep"
    assert str(e.value) == f"heli.sweep needs {module}, which is not installed: pip install 'heli[sweep]'"
    assert no_runs == []


@pytest.mark.parametrize("out, module", [("r.parquet", "pyarrow"), ("r.nc", "h5netcdf"), ("r.zarr", "zarr")])
def test_heli_sweep_checks_the_writer_of_its_output_before_running(monkeypatch, no_runs, tmp_path, capsys,
                                                                   out, module) -> None:
    keep = "metrics" if out.endswith("parquet") else "trajectories"
    spec = tmp_path / "s.toml"
    spec.write_text(f'base = "case_b_proposed"\nkeep = "{keep}"\n[set]\n"simulation.t_end" = 0.1\n'
                    '[vary]\n"observer.r1" = [0.1, 0.8]\n')
    missing(monkeypatch, module)
    assert main(["sweep", str(spec), "--out", str(tmp_path / out)]) == 2
    err = capsys.readouterr().err
    assert f"needs {module}, which is not installed: pip install 'heli[sweep]'" in err
    assert no_runs == [] and not (tmp_path / out).exists()


def test_result_tables_name_the_data_extra(monkeypatch) -> None:
    r = heli.simulate(BASE)
    missing(monkeypatch, "pandas")
    with pytest.raises(MissingDependencyError, match=r"Result.to_pandas needs pandas, which is not "
                       r"installed: pip install 'heli\[data\]'"):
        r.to_pandas()
    missing(monkeypatch, "xarray")
    with pytest.raises(MissingDependencyError, match=r"pip install 'heli\[data\]'"):
        r.to_xarray()


def test_a_mat_export_without_scipy_names_the_mat_extra(monkeypatch, tmp_path) -> None:
    from heli.realtime.export import export_log

    missing(monkeypatch, "scipy", "scipy.io")
    with pytest.raises(MissingDependencyError, match=r"pip install 'heli\[mat\]'"):
        export_log(tmp_path / "absent.helilog", "mat")  # before the log is even read


def test_heli_reproduce_without_scipy_stops_before_any_run(monkeypatch, tmp_path, capsys) -> None:
    """Its identification of a real Aero 2 needs scipy ([identify]); without
    it the command stops before the first simulation, naming the extra."""
    ran: list = []
    monkeypatch.setattr("heli.reproduce.pipeline.run_all", lambda *a, **k: ran.append(a))
    missing(monkeypatch, "scipy", "scipy.optimize")
    assert main(["reproduce", "--quick", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "heli reproduce (its identification of a real Aero 2) needs scipy, which is not installed: " \
           "pip install 'heli[identify]'" in err
    assert ran == []
