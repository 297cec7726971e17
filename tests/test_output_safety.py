"""Outputs are safe under bad names, crashes and interruption: nothing is
written outside the output directory, every output file is replaced whole or
not at all, an interrupted sweep resumes with only its missing runs (and
gives the uninterrupted table, bit for bit), and ``heli run`` never destroys
an existing log nor opens one before its start-up checks have passed."""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import heli
import heli.sweep as hs
from heli import ConfigError, FileError
from heli.cli import main
from heli.io.paths import inside

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_output_safety")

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
    from heli.io.paths import is_safe_name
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
    assert main(["run", spec, "--duration", "0.05", "--watchdog", "1", "--no-overrun-budget",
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


def test_plot_sweep_default_figure_stays_beside_the_results(tmp_path, capsys, frame) -> None:
    results = tmp_path / "r.parquet"
    hs.save(frame, results)
    assert main(["plot-sweep", str(results), "--hist", "../../../escaped"]) == 2
    assert "not inside the output directory" in capsys.readouterr().err


# -- 5. outputs replaced whole or not at all ----------------------------------------------------

class Crash(Exception):
    """A writer dying halfway (the disk filled, the process was killed)."""


def torn(target) -> None:
    """Write 4 bytes where the writer was told to, then die."""
    if hasattr(target, "write"):
        target.write(b"torn" if "b" in getattr(target, "mode", "b") else "torn")
    elif Path(target).is_dir():
        (Path(target) / "zarr.json").write_bytes(b"torn")
    else:
        Path(target).write_bytes(b"torn")
    raise Crash


@pytest.mark.parametrize("directory", [False, True])
def test_atomic_path_replaces_whole_or_not_at_all(tmp_path, directory) -> None:
    from heli.io.atomic import atomic_path

    target = tmp_path / ("store.zarr" if directory else "f.bin")

    def write(content: bytes, fail: bool) -> None:
        with atomic_path(target, directory=directory) as tmp:
            (tmp / "data" if directory else tmp).write_bytes(content)
            if fail:
                raise Crash

    def read() -> bytes:
        return (target / "data" if directory else target).read_bytes()

    write(b"old", fail=False)
    with pytest.raises(Crash):
        write(b"new", fail=True)
    assert read() == b"old" and listing(tmp_path) == [target.name]
    write(b"new", fail=False)
    assert read() == b"new" and listing(tmp_path) == [target.name]


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    return hs.sweep(heli.preset("case_b_proposed").with_(TINY), {"observer.r1": [0.08, 0.8]})


@pytest.fixture(scope="module")
def dataset() -> object:
    return hs.sweep(heli.preset("case_b_proposed").with_(TINY), {"observer.r1": [0.08, 0.8]},
                    keep="trajectories")


@pytest.mark.parametrize("name", ["r.parquet", "r.nc", "r.zarr"])
def test_a_crash_while_saving_sweep_results_keeps_the_old_file(tmp_path, monkeypatch, frame, dataset,
                                                               name) -> None:
    import xarray as xr

    from heli.sweep import storage

    result = frame if name.endswith("parquet") else dataset
    path = tmp_path / name
    hs.save(result, path)
    import pyarrow.parquet as pq

    monkeypatch.setattr(pq, "write_table", lambda table, p, **kw: torn(p))
    monkeypatch.setattr(xr.Dataset, "to_netcdf", lambda self, p, **kw: torn(p))
    monkeypatch.setattr(storage, "_save_netcdf", lambda result, p: torn(p))  # netCDF goes through memory
    monkeypatch.setattr(xr.Dataset, "to_zarr", lambda self, p, **kw: torn(p))
    with pytest.raises(Crash):
        hs.save(result.iloc[:1] if name.endswith("parquet") else result.isel(run=[0]), path)
    back = hs.load(path)
    if name.endswith("parquet"):
        pd.testing.assert_frame_equal(back, frame, check_exact=True)
    else:
        assert back.identical(dataset)
    assert listing(tmp_path) == [name]


def test_a_crash_while_saving_a_result_scenario_or_figure_keeps_the_old_files(tmp_path, monkeypatch) -> None:
    import matplotlib.figure
    import tomli_w

    from heli.run.plotting import plot_result

    r = heli.simulate(heli.preset("case_b_proposed").with_(TINY))
    r.save(tmp_path / "r.npz")
    r.scenario.save(tmp_path / "s.toml")
    plot_result(r, tmp_path / "f.png")
    before = {name: (tmp_path / name).read_bytes() for name in listing(tmp_path)}
    monkeypatch.setattr(np, "savez_compressed", lambda f, **arrays: torn(f))
    monkeypatch.setattr(tomli_w, "dump", lambda data, f: torn(f))
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, p, **kw: torn(p))
    for write in (lambda: r.save(tmp_path / "r.npz"), lambda: r.scenario.save(tmp_path / "s.toml"),
                  lambda: plot_result(r, tmp_path / "f.png")):
        with pytest.raises(Crash):
            write()
    assert {name: (tmp_path / name).read_bytes() for name in listing(tmp_path)} == before


def test_a_crash_while_writing_the_reproduce_tables_keeps_the_old_ones(tmp_path) -> None:
    from heli.reproduce.writing.tables import write_csv, write_markdown

    unwritable = "\udc80"  # a lone surrogate: the text write fails halfway, like a full disk
    for write, name in ((write_csv, "metrics.csv"), (lambda p, r: write_markdown(p, r, "t"), "metrics.md")):
        write(tmp_path / name, [{"run": "a", "x": 1.0}, {"run": "b", "x": 2.0}])
        before = (tmp_path / name).read_bytes()
        with pytest.raises(UnicodeEncodeError):
            write(tmp_path / name, [{"run": "c", "x": 3.0}, {"run": unwritable, "x": 4.0}])
        assert (tmp_path / name).read_bytes() == before
    assert listing(tmp_path) == ["metrics.csv", "metrics.md"]


# -- 5. checkpoints and --resume ----------------------------------------------------------------

#: Every status in six runs (seed 4): ok, diverged, and run 5 invalid.
VARY = {"observer.r1": [0.08, 0.8], "observer.P11": {"normal": [300.0, 300.0]},
        "simulation.divergence_limit": {"choice": [1000.0, 0.05]}}
N, SEED, CHUNK = 3, 4, 2


class Interrupt(BaseException):
    """What kills the sweep after some chunks (a BaseException, like Ctrl-C)."""


@pytest.fixture
def chunks(monkeypatch) -> dict:
    """Counts the runs sent to the core; ``calls["die_at"]`` = k kills the k-th chunk."""
    import heli.sweep.runner as runner

    real, lock = runner.run_chunk, threading.Lock()
    calls = {"chunks": 0, "runs": 0, "die_at": None}

    def counted(jsons, *args, **kwargs):
        with lock:
            calls["chunks"] += 1
            if calls["chunks"] == calls["die_at"]:
                raise Interrupt
            calls["runs"] += len(jsons)
        return real(jsons, *args, **kwargs)

    monkeypatch.setattr(runner, "run_chunk", counted)
    return calls


def _spec_file(tmp_path) -> str:
    heli.preset("case_b_proposed").with_(TINY).save(tmp_path / "base.toml")
    (tmp_path / "spec.toml").write_text(
        f'base = "base.toml"\nn = {N}\nseed = {SEED}\nchunk_size = {CHUNK}\n\n[vary]\n'
        '"observer.r1" = [0.08, 0.8]\n"observer.P11" = { normal = [300.0, 300.0] }\n'
        '"simulation.divergence_limit" = { choice = [1000.0, 0.05] }\n')
    return str(tmp_path / "spec.toml")


def test_heli_sweep_resume_runs_only_the_missing_runs(tmp_path, chunks, capsys) -> None:
    spec, out, parts = _spec_file(tmp_path), tmp_path / "r.parquet", tmp_path / "r.parquet.parts"
    assert main(["sweep", spec, "--out", str(tmp_path / "whole.parquet"), "--workers", "1"]) == 0
    whole = hs.load(tmp_path / "whole.parquet")
    assert set(whole["status"]) == {"ok", "diverged", "invalid"}
    assert not (tmp_path / "whole.parquet.parts").exists()  # removed once the results are written

    chunks.update(chunks=0, runs=0, die_at=3)
    with pytest.raises(Interrupt):
        main(["sweep", spec, "--out", str(out), "--workers", "1"])
    assert not out.exists() and chunks["runs"] == 4
    assert sorted(pd.read_parquet(parts)["run"]) == [0, 1, 2, 3]  # the chunks done, saved
    capsys.readouterr()

    assert main(["sweep", spec, "--out", str(out)]) == 2  # no --resume: nothing thrown away
    err = capsys.readouterr().err
    assert str(parts) in err and "--resume" in err and sorted(pd.read_parquet(parts)["run"]) == [0, 1, 2, 3]

    chunks.update(chunks=0, runs=0, die_at=None)
    assert main(["sweep", spec, "--out", str(out), "--workers", "1", "--resume"]) == 0
    assert chunks["runs"] == 1  # run 4; run 5 is invalid, decided again without running
    assert "resumed from" in capsys.readouterr().out and not parts.exists()
    resumed = hs.load(out)
    pd.testing.assert_frame_equal(resumed, whole, check_exact=True)
    assert resumed.equals(whole) and resumed.attrs == whole.attrs


def _saved_runs(parts: Path) -> int:
    import pyarrow.parquet as pq

    return sum(pq.read_metadata(p).num_rows for p in parts.glob("part-*.parquet"))


@pytest.mark.parametrize("threads", [0, 2])
def test_a_resumed_trajectory_sweep_is_identical(tmp_path, chunks, threads) -> None:
    base = heli.preset("case_b_proposed").with_(TINY)
    args = {"base": base, "vary": VARY, "n": N, "seed": SEED, "keep": "trajectories", "chunk_size": CHUNK}

    def sweep(**kwargs):
        if not threads:
            return hs.sweep(**args, **kwargs)
        with ThreadPoolExecutor(threads) as ex:
            return hs.sweep(**args, **kwargs, executor=ex)

    whole = sweep()
    parts = tmp_path / "parts"
    chunks.update(chunks=0, runs=0, die_at=2)
    with pytest.raises(Interrupt):
        sweep(checkpoint=parts)
    done = _saved_runs(parts)
    assert done < 5 and (threads or done == 2)  # on threads, the chunks finished before the death
    chunks.update(chunks=0, runs=0, die_at=None)
    with pytest.raises(FileError, match="resume"):
        sweep(checkpoint=parts)
    with pytest.raises(FileError, match="another sweep"):
        hs.sweep(**{**args, "seed": SEED + 1}, checkpoint=parts, resume=True)
    resumed = sweep(checkpoint=parts, resume=True)
    assert chunks["runs"] == 5 - done  # five runs go to the core, the sixth is invalid
    assert resumed.identical(whole)


# -- 6. heli run never destroys a log ---------------------------------------------------------

RUN = ["--duration", "0.05", "--rate", "500", "--watchdog", "1", "--no-overrun-budget", "--quiet"]


@pytest.fixture
def precious(tmp_path) -> Path:
    path = tmp_path / "old.helilog"
    path.write_bytes(b"a log of a run that cannot be repeated" * 1000)
    return path


def test_heli_run_refuses_an_existing_log_unless_forced(precious, capsys) -> None:
    before = precious.read_bytes()
    assert main(["run", "exp_b_proposed", "--log", str(precious), *RUN]) == 2
    err = capsys.readouterr().err
    assert str(precious) in err and "already exists" in err and "--force" in err
    assert precious.read_bytes() == before
    assert main(["run", "exp_b_proposed", "--log", str(precious), "--force", *RUN]) == 0
    assert heli.load_log(precious).reason == "completed"


def test_a_duration_over_the_memory_budget_fails_before_the_log_opens(precious, capsys) -> None:
    from heli.hardware import VirtualAero2
    from heli.realtime import run

    s, before = heli.preset("exp_b_proposed"), precious.read_bytes()
    with pytest.raises(ConfigError) as e:
        run(s, VirtualAero2(s), 1e9, 500.0, precious, overwrite_log=True)
    assert e.value.field == "duration" and "GiB" in str(e.value)
    assert main(["run", "exp_b_proposed", "--log", str(precious), "--force", *RUN[2:],
                 "--duration", "1e9"]) == 2
    captured = capsys.readouterr()
    assert "duration 1e+09 s at 500 Hz" in captured.err and "Traceback" not in captured.err
    assert "log:" not in captured.out  # no summary of the file it did not write
    assert precious.read_bytes() == before


def test_the_budget_is_the_documented_constant() -> None:
    from heli.realtime.budget import BYTES_PER_PERIOD, MEMORY_BUDGET, check_duration

    assert MEMORY_BUDGET == 2 * 1024**3 and BYTES_PER_PERIOD == 20
    longest = MEMORY_BUDGET / BYTES_PER_PERIOD / 1000.0
    check_duration(0.999 * longest, 1000.0)
    with pytest.raises(ConfigError, match="at most 107374 s at this rate"):
        check_duration(1.001 * longest, 1000.0)


def test_run_and_the_writer_refuse_an_existing_log(precious) -> None:
    from heli.hardware import VirtualAero2
    from heli.realtime import run
    from heli.realtime.log import LogWriter

    s, before = heli.preset("exp_b_proposed"), precious.read_bytes()
    b = VirtualAero2(s)
    with pytest.raises(FileError, match="already exists: refusing to overwrite it"):
        run(s, b, 0.05, 500.0, precious)
    assert precious.read_bytes() == before and list(b.events) == []  # the machine untouched
    with pytest.raises(FileError, match="already exists"):
        LogWriter(precious, {}, 500.0)
    LogWriter(precious, {}, 500.0, overwrite=True).close({"reason": "completed"})
    assert precious.read_bytes().startswith(b"HELILOG\x01")


def test_a_log_in_a_missing_directory_is_a_clear_error(tmp_path, capsys) -> None:
    log = tmp_path / "no" / "such" / "dir" / "x.helilog"
    assert main(["run", "exp_b_proposed", "--log", str(log), *RUN]) == 2
    err = capsys.readouterr().err
    assert err.startswith("heli: error: log ") and "does not exist" in err and "Traceback" not in err
    assert main(["run", "exp_b_proposed", "--log", str(tmp_path), *RUN]) == 2
    assert "is a directory" in capsys.readouterr().err
