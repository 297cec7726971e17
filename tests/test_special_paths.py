"""Every writer of heli, walked over the kinds of path that are not a file it
could have written (robustness rule 1): a character device is written through
and stays a device; a FIFO, a socket, a directory where a file is expected, or
a file where a directory is, is a FileError naming the path, never renamed
over and never waited on; and a device that fails the write (a full one) is a
FileError naming the cause, not a traceback.

The devices are made with mknod inside the test's directory when the tests
run as root (the usual case in containers, where a rename over /dev/null
would succeed); otherwise the system's /dev/null and /dev/full serve, which
an unprivileged rename cannot replace."""

from __future__ import annotations

import os
import signal
import socket
import stat
from collections.abc import Callable, Iterator
from pathlib import Path

import pandas as pd
import pytest

import heli
import heli.sweep as hs
from heli import FileError
from heli.cli import main
from special_files import device, fifo

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_special_paths")

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
#: A writer that blocks on a FIFO fails the test after this long, s.
HANG_S = 20


@pytest.fixture(autouse=True)
def no_hang() -> Iterator[None]:
    """A write that blocks (a FIFO without a reader) fails instead of hanging."""
    def expire(signum, frame):
        raise TimeoutError(f"a writer blocked for {HANG_S} s")
    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(HANG_S)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.fixture
def unix_socket(tmp_path) -> Iterator[Callable[[str], Path]]:
    """Makes a bound Unix socket named with a suffix."""
    made: list[socket.socket] = []

    def make(suffix: str = "") -> Path:
        path = tmp_path / f"sock{suffix}"
        made.append(socket.socket(socket.AF_UNIX))
        made[-1].bind(str(path))
        return path
    yield make
    for s in made:
        s.close()


@pytest.fixture(scope="module")
def result() -> heli.Result:
    return heli.simulate(heli.preset("case_b_proposed").with_(TINY))


@pytest.fixture(scope="module")
def log(tmp_path_factory) -> Path:
    from heli.hardware import VirtualAero2
    from heli.realtime import run
    from heli.realtime.simclock import SimulatedClock

    s, clock = heli.preset("exp_b_proposed"), SimulatedClock()
    path = tmp_path_factory.mktemp("log") / "run.helilog"
    run(s, VirtualAero2(s, clock=clock.now), 0.05, 500.0, path, clock=clock)
    return path


@pytest.fixture(scope="module")
def sweep_table(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("sweep") / "r.parquet"
    hs.save(hs.sweep(heli.preset("case_b_proposed").with_(TINY), {"observer.r1": [0.8, 1.0]}), path)
    return path


def writers(result: heli.Result, log: Path, sweep_table: Path) -> dict[str, Callable[[Path], object]]:
    """Each writer of a file, as a call on its target path (named with the
    suffix of :data:`WRITERS`)."""
    from heli.io.atomic import atomic_open
    from heli.run.plotting import plot_result
    from heli.realtime.export import export_log

    def cli(*argv: str) -> None:
        code = main(list(argv))
        if code:
            raise AssertionError(f"heli {' '.join(argv)} exited {code}")

    def text(p: Path) -> None:
        with atomic_open(p, "w") as f:
            f.write("text")

    return {
        "atomic_open": text,
        "Result.save": result.save,
        "Scenario.save": result.scenario.save,
        "plot_result": lambda p: plot_result(result, p),
        "sweep.save parquet": lambda p: hs.save(pd.read_parquet(sweep_table), p),
        "export_log csv": lambda p: export_log(log, "csv", p),
        "heli log export parquet": lambda p: cli("log", "export", str(log), "--to", "parquet",
                                                 "--out", str(p)),
        "heli plot-sweep": lambda p: cli("plot-sweep", str(sweep_table), "--hist", "t_last", "--out", str(p)),
    }


#: The keys of :func:`writers` (checked there), for the parameters, with the
#: suffix of each one's output.
WRITERS = {"atomic_open": ".txt", "Result.save": ".npz", "Scenario.save": ".toml", "plot_result": ".png",
           "sweep.save parquet": ".parquet", "export_log csv": ".csv", "heli log export parquet": ".parquet",
           "heli plot-sweep": ".png"}


def _call(name, target, result, log, sweep_table, capsys) -> tuple[int | None, str]:
    """Run writer ``name`` on ``target``: (None, "") when it succeeded, else
    (2, its message), whether it raised a FileError or the CLI exited 2."""
    table = writers(result, log, sweep_table)
    assert list(table) == list(WRITERS)
    write = table[name]
    try:
        write(target)
    except FileError as e:
        return 2, str(e)
    except AssertionError as e:
        if "exited 2" in str(e):
            return 2, capsys.readouterr().err
        raise
    return None, ""


@pytest.mark.parametrize("name", WRITERS)
def test_a_character_device_is_written_through_and_stays_a_device(name, tmp_path, result, log,
                                                                   sweep_table, capsys) -> None:
    null = device(tmp_path, "null", WRITERS[name])
    code, message = _call(name, null, result, log, sweep_table, capsys)
    assert code is None, message
    assert stat.S_ISCHR(os.stat(null).st_mode) and (null.is_symlink() or stat.S_ISCHR(os.lstat(null).st_mode))
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


@pytest.mark.parametrize("name", WRITERS)
def test_a_full_device_is_a_file_error_naming_the_cause(name, tmp_path, result, log, sweep_table,
                                                        capsys) -> None:
    full = device(tmp_path, "full", WRITERS[name])
    code, message = _call(name, full, result, log, sweep_table, capsys)
    assert code == 2 and str(full) in message and "No space left on device" in message
    assert "Traceback" not in message and stat.S_ISCHR(os.stat(full).st_mode)


@pytest.mark.parametrize("kind", ["fifo", "socket", "directory"])
@pytest.mark.parametrize("name", WRITERS)
def test_what_heli_did_not_write_is_never_replaced(name, kind, tmp_path, unix_socket, result, log,
                                                   sweep_table, capsys) -> None:
    if kind == "fifo":
        target = fifo(tmp_path, WRITERS[name])
    elif kind == "socket":
        target = unix_socket(WRITERS[name])
    else:
        target = tmp_path / f"d{WRITERS[name]}"
        target.mkdir()
        (target / "keep").write_text("precious")
    mode = os.stat(target).st_mode
    code, message = _call(name, target, result, log, sweep_table, capsys)
    what = {"fifo": "a FIFO", "socket": "a socket", "directory": "a directory"}[kind]
    assert code == 2 and str(target) in message and f"it is {what}, not a regular file" in message
    assert os.stat(target).st_mode == mode
    if kind == "directory":
        assert (target / "keep").read_text() == "precious"


def test_a_directory_store_refuses_a_file_or_a_device(tmp_path) -> None:
    from heli.io.atomic import atomic_path

    plain = tmp_path / "store.zarr"
    plain.write_text("precious")
    for target, what in ((plain, "a regular file"), (device(tmp_path, "null"), "a character device")):
        with pytest.raises(FileError, match=f"it is {what}, not a directory"):
            with atomic_path(target, directory=True):
                pass
    assert plain.read_text() == "precious"


@pytest.mark.parametrize("kind", ["fifo", "socket", "null"])
def test_a_log_must_be_a_regular_file(kind, tmp_path, unix_socket, capsys) -> None:
    from heli.realtime.log import LogWriter

    target = {"fifo": lambda: fifo(tmp_path), "socket": unix_socket,
              "null": lambda: device(tmp_path, "null")}[kind]()
    mode = os.stat(target).st_mode
    for overwrite in (False, True):
        with pytest.raises(FileError, match="not a regular file"):
            LogWriter(target, {}, 500.0, overwrite=overwrite)
    assert main(["run", "exp_b_proposed", "--log", str(target), "--force", "--duration", "0.05",
                 "--quiet", "--clock", "simulated"]) == 2
    assert "not a regular file" in capsys.readouterr().err and os.stat(target).st_mode == mode


def test_heli_simulate_refuses_an_output_directory_that_is_a_device(tmp_path, capsys) -> None:
    heli.preset("case_b_proposed").with_(TINY).save(tmp_path / "s.toml")
    null = device(tmp_path, "null")
    assert main(["simulate", str(tmp_path / "s.toml"), "--out", str(null)]) == 2
    err = capsys.readouterr().err
    assert str(null) in err and "Traceback" not in err and stat.S_ISCHR(os.stat(null).st_mode)
