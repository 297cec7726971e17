"""Family "write failures": every writer of heli (the library's and the
command line's) on a full filesystem (a tmpfs of 64 kB, filled), a read-only
one, a file-size limit (``RLIMIT_FSIZE`` of 4 kB in the worker, EFBIG), a
path whose parent is a file, a name too long, /dev/full, /dev/null, a FIFO
and a directory where a file goes. Clean: a FileError (the command line: exit
2 and one line) naming the path and the cause, what was there before
unchanged and no temporary left; where writing is right (/dev/null written
through, a file under the size limit) the write succeeds and the device
stays a device; a log, which heli reads back, is a regular file only:
a device, FIFO or directory is refused naming it. The tmpfs conditions need root; without it they are not
drawn."""

from __future__ import annotations

import contextlib
import io
import os
import random
import resource
import shutil
import stat
from pathlib import Path

WRITERS = {"atomic_open": ".txt", "Result.save": ".npz", "Scenario.save": ".toml", "plot_result": ".png",
           "sweep.save (.parquet)": ".parquet", "sweep.save (.nc)": ".nc", "sweep.save (.zarr)": ".zarr",
           "export_log csv": ".csv", "export_log mat": ".mat", "LogWriter": ".helilog",
           "sweep checkpoint": "", "heli simulate --out": "", "heli sweep --out": ".parquet",
           "heli run --log": ".helilog", "heli log export": ".parquet", "heli plot-sweep": ".png"}
#: The writers of run logs, which refuse anything but a regular file.
LOGS = {"LogWriter", "heli run --log"}
#: The writers whose output is a directory.
DIRECTORIES = {"sweep.save (.zarr)", "sweep checkpoint", "heli simulate --out"}
CONDITIONS = {"full filesystem": "No space left on device", "read-only filesystem": "Read-only file system",
              "file-size limit": "File too large", "parent is a file": "Not a directory",
              "name too long": "File name too long", "/dev/full": "No space left on device",
              "/dev/null": "", "a FIFO": "it is a FIFO", "a directory": "it is a directory"}
#: The file-size limit of the EFBIG condition, bytes.
FSIZE = 4096


def slug(writer: str) -> str:
    return "".join(ch if ch.isalnum() else "-" for ch in writer).strip("-")


def gen_writes(rng: random.Random, n: int, root: bool) -> list:
    conditions = [c for c in CONDITIONS if root or "filesystem" not in c]
    return [(rng.choice(sorted(WRITERS)), rng.choice(conditions)) for _ in range(n)]


class Exit2(Exception):
    """A command that exited 2; its message is the stderr."""


_MADE: dict = {}


def _made(env: dict) -> dict:
    import heli
    import heli.sweep as hs

    if not _MADE:
        _MADE.update(result=heli.load_result(env["npz"]), table=hs.load(env["parquet"]),
                     scenario=heli.load_scenario(env["scenario"]))
        _MADE["dataset"] = hs.sweep(_MADE["scenario"], {"observer.r1": [0.8]}, keep="trajectories")
    return _MADE


def _call(writer: str, target: Path, env: dict) -> None:
    import heli.sweep as hs
    from heli.cli import main
    from heli.io.atomic import atomic_open
    from heli.realtime.export import export_log
    from heli.realtime.log import COLUMNS, LogWriter
    from heli.run.plotting import plot_result

    m = _made(env)

    def cli(*argv: str) -> None:
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(list(argv))
        if code == 2:
            raise Exit2(err.getvalue())
        if code:
            raise AssertionError(f"exit {code}: {err.getvalue()[-300:]}")

    if writer == "atomic_open":
        with atomic_open(target, "w") as f:
            f.write("text" * 4000)
    elif writer in ("Result.save", "Scenario.save"):
        (m["result"] if writer == "Result.save" else m["scenario"]).save(target)
    elif writer == "plot_result":
        plot_result(m["result"], target)
    elif writer.startswith("sweep.save"):
        hs.save(m["table"] if writer.endswith("(.parquet)") else m["dataset"], target)
    elif writer.startswith("export_log"):
        export_log(env["log"], writer.split()[-1], target)
    elif writer == "LogWriter":
        w = LogWriter(target, {"scenario": m["scenario"].to_dict(), "rate_hz": 500.0}, 500.0)
        for k in range(500):
            w.append((k / 500.0,) + (0.0,) * (len(COLUMNS) - 1))
        w.close({"reason": "completed"})
        if getattr(w, "failure", None):
            raise w.failure
    elif writer == "sweep checkpoint":
        hs.sweep(m["scenario"], {"observer.r1": [0.8, 1.0]}, checkpoint=target)
    elif writer == "heli simulate --out":
        cli("simulate", env["scenario"], "--out", str(target))
    elif writer == "heli sweep --out":
        cli("sweep", env["spec"], "--out", str(target))
    elif writer == "heli run --log":
        cli("run", "exp_b_proposed", "--backend", "virtual", "--clock", "simulated", "--duration", "0.5",
            "--quiet", "--log", str(target))
    elif writer == "heli log export":
        cli("log", "export", env["log"], "--to", "parquet", "--out", str(target))
    else:
        cli("plot-sweep", env["parquet"], "--hist", "t_last", "--out", str(target))


def _target(writer: str, condition: str, where: Path, env: dict) -> tuple[Path, bytes | None]:
    """The path the writer is given, and the bytes put there before (None: nothing)."""
    suffix = WRITERS[writer]
    name = f"out-{slug(writer)}{suffix}"
    if condition == "full filesystem":  # named for the worker: two write there at once
        return Path(env["full"]) / f"{where.parent.name}-{name}", None
    if condition == "read-only filesystem":
        target = Path(env["ro"]) / name
        return target, target.read_bytes() if target.is_file() else None
    if condition == "parent is a file":
        (where / "file").write_text("precious")
        return where / "file" / name, None
    if condition == "name too long":
        return where / ("x" * 300 + suffix), None
    target = where / name
    if condition in ("/dev/full", "/dev/null"):
        dev = "/dev/" + condition.split("/")[-1]
        if os.geteuid() == 0:
            os.mknod(target, 0o666 | stat.S_IFCHR, os.stat(dev).st_rdev)
        else:
            target.symlink_to(dev)
    elif condition == "a FIFO":
        os.mkfifo(target)
    elif condition == "a directory" and writer not in DIRECTORIES:
        target.mkdir()
        (target / "keep").write_text("precious")
    elif writer not in DIRECTORIES and writer not in ("LogWriter", "heli run --log"):
        target.write_bytes(b"old")  # a previous output, to be kept whole if the write fails
        return target, b"old"
    return target, None


def _outcome(writer: str, target: Path, env: dict, condition: str) -> tuple[str, str]:
    import heli

    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    if condition == "file-size limit":
        resource.setrlimit(resource.RLIMIT_FSIZE, (FSIZE, hard))
    try:
        _call(writer, target, env)
        return "wrote", ""
    except heli.FileError as e:
        return "FileError", str(e)
    except Exit2 as e:
        return "exit 2", str(e)
    except heli.HeliError as e:
        return "other HeliError", f"{type(e).__name__}: {e}"
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def _judge(writer: str, condition: str, target: Path, before: bytes | None, what: str, message: str):
    where = f"{writer} on {condition}"
    dir_writer = writer in DIRECTORIES
    if what == "exit 2" and not (message.startswith("heli: error: ") and message.count("\n") == 1):
        return "crash", f"{where}: exit 2 but not one error line: {message[:300]!r}"
    if "Traceback" in message:
        return "crash", f"{where}: a traceback: {message[-300:]}"
    if before is not None and target.read_bytes() != before:
        return "wrong-silent", f"{where}: the previous file changed ({what}: {message[:200]})"
    mine = f".{target.name}."  # atomic's temporaries of this target (another worker's are not its)
    left = [p.name for p in target.parent.iterdir() if p.name.startswith(mine)] if target.parent.is_dir() else []
    if left:
        return "wrong-silent", f"{where}: temporaries left: {left}"
    if condition in ("/dev/full", "/dev/null") and not (target.is_symlink() or stat.S_ISCHR(os.lstat(target).st_mode)):
        return "wrong-silent", f"{where}: the device was replaced"
    if writer in LOGS and condition in ("/dev/full", "/dev/null", "a FIFO", "a directory") and what != "wrote":
        named = str(target) in message  # a log is a regular file heli reads back (docs/realtime.md)
        return ("clean", "a log is a regular file: refused") if named and "not a regular file" in message else \
            ("crash", f"{where}: the error names not the path and that a log is a regular file: {message[:300]}")
    if condition == "/dev/null" and not dir_writer:
        return ("clean", "written through") if what == "wrote" else ("crash", f"{where}: {what}: {message[:300]}")
    if condition == "file-size limit" and what == "wrote":
        return "clean", "under the limit"
    if condition == "a directory" and dir_writer and what == "wrote":
        return "clean", "wrote into the existing directory"
    if what == "wrote":
        return "wrong-silent", f"{where}: reported success"
    if what == "other HeliError":
        return "crash", f"{where}: {message[:300]}"
    named = str(target) in message or str(target.parent) in message or target.name[:40] in message
    cause = "character device" if condition == "/dev/null" or (dir_writer and condition == "/dev/full") \
        else CONDITIONS[condition]
    if not named or (cause not in message and "not a directory" not in message and "does not exist" not in message):
        return "crash", f"{where}: the error names not the path and the cause ({cause}): {message[:300]}"
    return "clean", "FileError naming the path and the cause"


def task_writes(payload, tmp: Path):
    writer, condition, env = payload
    where = tmp / "writes"
    shutil.rmtree(where, ignore_errors=True)
    where.mkdir()
    try:
        target, before = _target(writer, condition, where, env)
        what, message = _outcome(writer, target, env, condition)
        return _judge(writer, condition, target, before, what, message)
    finally:
        shutil.rmtree(where, ignore_errors=True)
        if env.get("full"):  # the full filesystem stays full: only its filler is kept
            for p in Path(env["full"]).iterdir():
                if p.name.startswith(f"{where.parent.name}-"):
                    shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)
