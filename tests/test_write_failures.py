"""Robustness rule 4 (issue 29): every failure to write is a FileError naming
the path and the cause (on the command line: exit 2 and one line), and
leaves what was there before as it was; a log that cannot be written ends
the run with its safe stop first, then the error, and a log out of room says
so in its end record (item 10).

Every writer is walked over every way a write fails: a full filesystem (a
tmpfs of a few kB, as root), a read-only one, a file-size limit (EFBIG:
``RLIMIT_FSIZE`` in a subprocess), a path whose parent is a file, and a name
too long."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import subprocess
import sys
import textwrap
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

import heli
import heli.sweep as hs
from heli import FileError
from heli.cli import main
from heli.hardware import VirtualAero2
from heli.realtime import run
from heli.realtime.simclock import SimulatedClock
from special_files import fill

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_write_failures")

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
#: The causes each way of failing gives (strerror).
CAUSES = {"full": "No space left on device", "read-only": "Read-only file system",
          "parent is a file": "Not a directory", "name too long": "File name too long",
          "file-size limit": "File too large"}


class Exit2(Exception):
    """A command that exited 2, with its stderr."""


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> dict:
    """What the writers write: a result, a log, a sweep table, specs."""
    d = tmp_path_factory.mktemp("made")
    s = heli.preset("case_b_proposed").with_(TINY)
    s.save(d / "s.toml")
    result = heli.simulate(s)
    clock = SimulatedClock()
    log = d / "run.helilog"
    run(heli.preset("exp_b_proposed"), VirtualAero2(heli.preset("exp_b_proposed"), clock=clock.now), 0.05,
        500.0, log, clock=clock)
    (d / "spec.toml").write_text(f'base = "{d / "s.toml"}"\n[vary]\n"observer.r1" = [0.8, 1.0]\n')
    return {"dir": d, "scenario": s, "result": result, "log": log,
            "table": hs.sweep(s, {"observer.r1": [0.8, 1.0]})}


def writers(m: dict, capsys) -> dict[str, Callable[[Path], object]]:
    """Each writer as a call on its target (a file, or for the directory
    writers a directory), raising FileError or Exit2 when it fails."""
    from heli.io.atomic import atomic_open
    from heli.realtime.export import export_log
    from heli.realtime.log import COLUMNS, LogWriter

    def cli(*argv: str) -> None:
        if main(list(argv)) == 2:
            raise Exit2(capsys.readouterr().err)

    def text(p: Path) -> None:
        with atomic_open(p, "w") as f:
            f.write("text" * 2000)

    def log(p: Path) -> None:
        w = LogWriter(p, {"scenario": m["scenario"].to_dict(), "rate_hz": 500.0}, 500.0)
        for k in range(2000):
            w.append((k / 500.0,) + (0.0,) * (len(COLUMNS) - 1))
        w.close({"reason": "completed"})
        if w.failure:
            raise w.failure

    return {
        "atomic_open": text, "Result.save": m["result"].save, "Scenario.save": m["scenario"].save,
        "sweep.save": lambda p: hs.save(m["table"], p),
        "export_log": lambda p: export_log(m["log"], "csv", p),
        "LogWriter": log,
        "sweep checkpoint": lambda p: hs.sweep(m["scenario"], {"observer.r1": [0.8, 1.0]}, checkpoint=p),
        "heli simulate --out": lambda p: cli("simulate", str(m["dir"] / "s.toml"), "--out", str(p)),
        "heli sweep": lambda p: cli("sweep", str(m["dir"] / "spec.toml"), "--out", str(p)),
        "heli run --log": lambda p: cli("run", "exp_b_proposed", "--log", str(p), "--duration", "0.5",
                                        "--quiet", "--clock", "simulated"),
        "heli log export": lambda p: cli("log", "export", str(m["log"]), "--to", "parquet", "--out", str(p)),
    }


#: The suffix of each writer's target ("" for a directory).
SUFFIX = {"atomic_open": ".txt", "Result.save": ".npz", "Scenario.save": ".toml", "sweep.save": ".parquet",
          "export_log": ".csv", "LogWriter": ".helilog", "sweep checkpoint": "", "heli simulate --out": "",
          "heli sweep": ".parquet", "heli run --log": ".helilog", "heli log export": ".parquet"}


def failure(write: Callable[[Path], object], target: Path) -> str:
    """The message of the writer's failure on ``target`` (it must fail)."""
    with pytest.raises((FileError, Exit2)) as e:
        write(target)
    message = str(e.value)
    if isinstance(e.value, Exit2):
        assert message.startswith("heli: error: ") and message.count("\n") == 1, message
    assert "Traceback" not in message
    return message


@contextlib.contextmanager
def tmpfs(where: Path, size: str = "64k") -> Iterator[Path]:
    """A small tmpfs mounted at ``where`` (root only; else the test is skipped)."""
    where.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs",
                                            str(where)], capture_output=True).returncode:
        pytest.skip("needs root to mount a tmpfs")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)


@pytest.mark.parametrize("name", list(SUFFIX))
def test_a_full_filesystem(name, tmp_path, made, capsys) -> None:
    with tmpfs(tmp_path / "fs") as fs:
        target = fs / f"out{SUFFIX[name]}"
        fill(fs)
        message = failure(writers(made, capsys)[name], target)
        assert str(target) in message and CAUSES["full"] in message, message
        left = [p for p in fs.iterdir() if p.name != "filler"]  # nothing half-written left:
        assert all(p.is_dir() and not any(p.iterdir()) for p in left), left  # an empty --out at most


@pytest.mark.parametrize("name", list(SUFFIX))
def test_a_read_only_filesystem_keeps_the_old_file(name, tmp_path, made, capsys) -> None:
    with tmpfs(tmp_path / "fs", "4m") as fs:
        target = fs / f"out{SUFFIX[name]}"
        old = SUFFIX[name] not in ("", ".helilog")  # a log is never overwritten unasked
        if old:
            target.write_bytes(b"old")
        subprocess.run(["mount", "-o", "remount,ro", str(fs)], check=True)
        message = failure(writers(made, capsys)[name], target)
        assert str(target) in message and CAUSES["read-only"] in message, message
        assert not old or target.read_bytes() == b"old"


@pytest.mark.parametrize("how", ["parent is a file", "name too long"])
@pytest.mark.parametrize("name", list(SUFFIX))
def test_a_path_that_cannot_be(name, how, tmp_path, made, capsys) -> None:
    (tmp_path / "file").write_text("precious")
    target = (tmp_path / "file" / f"out{SUFFIX[name]}" if how == "parent is a file"
              else tmp_path / ("x" * 300 + SUFFIX[name]))
    message = failure(writers(made, capsys)[name], target)
    assert str(target) in message or str(target.parent) in message, message
    assert CAUSES[how] in message or "does not exist" in message or "not a directory" in message, message
    assert (tmp_path / "file").read_text() == "precious"


EFBIG_SCRIPT = textwrap.dedent("""
    import json, resource, sys
    from pathlib import Path
    sys.path.insert(0, {tests!r})
    import pytest, test_write_failures as t
    made = {{"dir": Path({made!r}), "scenario": __import__("heli").load_scenario({scenario!r}),
             "result": __import__("heli").load_result({result!r}), "log": Path({log!r}),
             "table": __import__("heli.sweep").sweep.load({table!r})}}
    class Capsys:
        def readouterr(self):
            return type("C", (), {{"err": "heli: error: (see stderr)\\n"}})()
    table = t.writers(made, Capsys())
    out = {{}}
    resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
    for name in table:
        target = Path({root!r}) / ("out-" + name.replace(" ", "_").replace("-", "") + t.SUFFIX[name])
        try:
            table[name](target)
            out[name] = "wrote"
        except t.FileError as e:
            out[name] = str(e)
        except t.Exit2:
            out[name] = "exit 2"
        except BaseException as e:
            out[name] = "RAW " + type(e).__name__ + ": " + str(e)
    print(json.dumps(out))
""")


def test_a_file_size_limit(tmp_path, made) -> None:
    """Every writer in one subprocess under RLIMIT_FSIZE = 2 kB (about 3 s)."""
    d = made["dir"]
    made["result"].save(d / "r.npz")
    hs.save(made["table"], d / "t.parquet")
    root = tmp_path / "efbig"
    root.mkdir()
    script = EFBIG_SCRIPT.format(tests=str(Path(__file__).parent), made=str(d), scenario=str(d / "s.toml"),
                                 result=str(d / "r.npz"), log=str(made["log"]), table=str(d / "t.parquet"),
                                 limit=2048, root=str(root))
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.splitlines()[-1])
    for name, what in out.items():
        assert not what.startswith("RAW"), (name, what)
        assert what == "exit 2" or CAUSES["file-size limit"] in what, (name, what)
    assert p.stderr.count("Traceback") == 0, p.stderr
    assert p.stderr.count("heli: error:") == sum(w == "exit 2" for w in out.values()), p.stderr
    assert p.stderr.count(CAUSES["file-size limit"]) >= sum(w == "exit 2" for w in out.values())


# -- a log that cannot be written: the safe stop first, then the error (items 4 and 10) -------------

class FailingOS:
    """``os`` for the log's writer, whose ``write`` fails with ``code`` on the
    ``n``-th frame of ``kind`` (b"D" data, b"E" end, b"H" the header) and,
    for data, every write after it until room is made (as a full disk does:
    the second cut of the file frees a frame's room); its ``fsync`` fails if
    ``kind`` is "fsync"."""

    def __init__(self, kind: bytes | str, n: int, code: int) -> None:
        self.kind, self.n, self.code, self.seen, self.cuts = kind, n, code, 0, 0

    def __getattr__(self, name: str):
        return getattr(os, name)

    def write(self, fd: int, data) -> int:
        first = bytes(data[:1]) if bytes(data[:8]) != b"HELILOG\x01" else b"H"
        self.seen += first == self.kind
        full = self.code == errno.ENOSPC and self.kind == b"D" and self.seen >= self.n and self.cuts < 2
        if first == self.kind and self.seen == self.n or full:
            raise OSError(self.code, os.strerror(self.code))
        return os.write(fd, data)

    def ftruncate(self, fd: int, length: int) -> None:
        self.cuts += 1
        os.ftruncate(fd, length)

    def fsync(self, fd: int) -> None:
        if self.kind == "fsync":
            raise OSError(self.code, os.strerror(self.code))
        os.fsync(fd)


FAILURES = {"the header": (b"H", 1, errno.EIO), "the 5th data frame, full": (b"D", 5, errno.ENOSPC),
            "the 5th data frame, EIO": (b"D", 5, errno.EIO), "the last flush": (b"D", 1, errno.ENOSPC),
            "the end record": (b"E", 1, errno.ENOSPC), "the fsync": ("fsync", 1, errno.EIO)}
#: Run time, s: 25 frames of 50 rows at 500 Hz; 25 rows, flushed at the end only.
DURATION = {"the last flush": 0.05}


@pytest.mark.parametrize("case", list(FAILURES))
def test_a_log_write_failure_safe_stops_then_reports(case, tmp_path, monkeypatch) -> None:
    import heli.realtime.writer as writer

    kind, n, code = FAILURES[case]
    failing = FailingOS(kind, n, code)
    s = heli.preset("exp_b_proposed")
    clock = SimulatedClock()
    backend = VirtualAero2(s, clock=clock.now)
    log = tmp_path / "run.helilog"
    monkeypatch.setattr(writer, "os", failing)
    with pytest.raises(FileError) as e:
        run(s, backend, DURATION.get(case, 0.5), 500.0, log, clock=clock, status_interval=10.0)
    monkeypatch.undo()
    assert str(log) in str(e.value) and os.strerror(code) in str(e.value), str(e.value)
    if kind == b"H":
        assert not log.exists() and not backend._enabled  # refused before the machine was touched
        return
    assert backend._closed and not backend._enabled and backend._u == (0.0, 0.0)  # the safe stop ran
    r = heli.load_log(log)
    if kind == b"E":
        assert r.end is None  # no room for it: the log reads as cut short, and the run said why
        return
    header, rows, end, intact = heli.realtime.read_log(log)
    if kind == "fsync":  # the end record was written; only its flush to disk failed
        assert end["stop"]["zero_volts"] and end["periods"] == len(rows)
        return
    if case == "the last flush":  # no whole data frame to give up for the end record
        assert end is None and len(rows) == 0
        return
    assert end["reason"] == "error" and "cannot write" in end["error"] and end["stop"]["zero_volts"]
    assert end["log_cut"]["why"] == e.value.message
    assert len(rows) + end["log_cut"]["rows_lost"] == end["periods"]
    # full: the 4 frames before the failed 5th, less the last, given up for the end record
    assert data_frames(log) == (3 if code == errno.ENOSPC else 4)


def data_frames(path: Path) -> int:
    """How many data frames a log holds (docs/realtime.md, "The log")."""
    from heli.realtime.frames import DATA, FRAME, MAGIC

    data, pos, n = path.read_bytes(), len(MAGIC), 0
    while pos + FRAME.size <= len(data):
        kind, length, _ = FRAME.unpack_from(data, pos)
        n += kind == DATA
        pos += FRAME.size + length
    return n


EFBIG_RUN = """
import resource, sys
resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
from heli.cli import main
sys.exit(main(["run", "exp_b_proposed", "--backend", "virtual", "--clock", "simulated", "--duration", "2",
               "--log", {log!r}, "--quiet"]))
"""


def test_a_log_that_reaches_the_file_size_limit_ends_with_its_cut(tmp_path) -> None:
    """heli run under RLIMIT_FSIZE = 64 kB (EFBIG, as a full disk gives ENOSPC):
    exit 2 with one line, the machine safe, the end record in place of the
    last data frame, saying the log was cut, why and how many rows were lost."""
    log = tmp_path / "cut.helilog"
    p = subprocess.run([sys.executable, "-c", EFBIG_RUN.format(limit=64 * 1024, log=str(log))],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    errors = [line for line in p.stderr.splitlines() if line.startswith("heli: error:")]
    assert errors == [f"heli: error: log {str(log)!r}: cannot write: File too large"], p.stderr
    assert "Traceback" not in p.stderr
    r = heli.load_log(log)
    end = r.end
    assert r.reason == "error" and end["stop"]["zero_volts"] and end["stop"]["disabled"]
    assert "File too large" in end["log_cut"]["why"] and log.stat().st_size <= 64 * 1024
    assert len(r.t) + end["log_cut"]["rows_lost"] == end["periods"] and len(r.t) > 0
    assert r.intact


def test_a_log_that_fills_a_filesystem_ends_with_its_cut(tmp_path, capsys) -> None:
    with tmpfs(tmp_path / "fs", "96k") as fs:
        log = fs / "full.helilog"
        assert main(["run", "exp_b_proposed", "--backend", "virtual", "--clock", "simulated",
                     "--duration", "2", "--log", str(log), "--quiet"]) == 2
        assert capsys.readouterr().err.endswith(f"log {str(log)!r}: cannot write: No space left on device\n")
        r = heli.load_log(log)
        assert r.reason == "error" and r.end["stop"]["disabled"] and r.intact
        assert len(r.t) + r.end["log_cut"]["rows_lost"] == r.end["periods"]
        rows = np.asarray(r.t)
        assert (np.diff(rows) > 0).all()
