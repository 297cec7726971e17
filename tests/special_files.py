"""Files that are not what a loader or a writer expects, made for the tests
of robustness rules 4-6 (tests/test_hostile_inputs.py, tests/test_write_failures.py):
devices, FIFOs, sparse files over a size limit, documents nested too deep,
and the public loaders, each as a call on a path."""

from __future__ import annotations

import contextlib
import os
import signal
import stat
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import heli
import heli.sweep as hs
from heli.realtime import read_log
from heli.reproduce.writing.runfile import load_runfile

#: A loader that blocks (a FIFO without a writer) fails the test after this long, s.
HANG_S = 20


@contextmanager
def no_hang(seconds: int = HANG_S) -> Iterator[None]:
    """A call that blocks fails with TimeoutError instead of hanging the suite."""
    def expire(signum, frame):
        raise TimeoutError(f"blocked for {seconds} s")
    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def device(directory: Path, name: str, suffix: str = "") -> Path:
    """A character device like /dev/``name`` (zero, null, full), named with
    ``suffix``: a node made with mknod as root, else a link to the system's."""
    system, path = Path("/dev") / name, directory / f"{name}{suffix}"
    if os.geteuid() == 0:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.stat(system).st_rdev)
    else:
        path.symlink_to(system)
    return path


def fifo(directory: Path, suffix: str = "") -> Path:
    path = directory / f"pipe{suffix}"
    os.mkfifo(path)
    return path


def fill(directory: Path) -> None:
    """Fill the filesystem of ``directory`` to its last byte (a file ``filler``)."""
    fd = os.open(directory / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        for block in (4096, 1):
            with contextlib.suppress(OSError):
                while True:
                    os.write(fd, bytes(block))
    finally:
        os.close(fd)


def sparse(directory: Path, suffix: str, size: int) -> Path:
    """A file of ``size`` bytes that occupies no disk (a hole)."""
    path = directory / f"huge{suffix}"
    with open(path, "wb") as f:
        f.truncate(size)
    return path


def validate_twin(directory: Path) -> int:
    """``heli identify --validate`` of a twin ``directory/twin.toml``, which
    reads the report ``twin.identification.json`` beside it (the test puts
    what it likes there) before the held-out experiment (absent here)."""
    from heli.cli import main

    params = directory / "twin.toml"
    if not params.exists():
        heli.preset("exp_b_proposed").save(params)
    return main(["identify", "--validate", str(directory / "absent.csv"), "--params", str(params)])


#: Every public loader of a file, with the suffix its files have.
LOADERS: dict[str, tuple[str, Callable[[Path], object]]] = {
    "heli.load_scenario": (".toml", heli.load_scenario),
    "heli.load_result": (".npz", heli.load_result),
    "heli.load_log": (".helilog", heli.load_log),
    "heli.realtime.read_log": (".helilog", read_log),
    "heli.sweep.load (.parquet)": (".parquet", hs.load),
    "heli.sweep.load (.nc)": (".nc", hs.load),
    "heli.sweep.load_spec": (".toml", hs.load_spec),
    "load_runfile": (".toml", load_runfile),
}
