"""Checkpoints of a sweep: the outcomes of each chunk, saved as soon as the
chunk finishes, so that an interrupted sweep resumes with only its missing
runs and gives the table it would have given uninterrupted.

A checkpoint is a directory (``heli sweep`` puts it beside the output:
``r.parquet.parts/``), a Parquet dataset of part files::

    _sweep.json                 which sweep: its description (base, vary, n, seed,
                                version), keep and the run count
    _lock                       the pid of the process using the checkpoint
    part-000000016.parquet      one chunk, from run 16: run, status, field, message,
                                metrics.<name> (float64) and, with trajectories,
                                trajectory.<signal> (list<double>, row-major);
                                its SHA-256 digest in the file's metadata

Every file is written whole (:mod:`heli.io.atomic`), so a crash at any instant
leaves complete parts only. ``pandas.read_parquet(directory)`` reads the
runs done so far (files starting with "_" are not part of the dataset). Runs
refused before running (invalid configurations) are not stored: they are
decided again, identically, on resume.

Nothing is merged unchecked: on resume every part is checked against its
digest and against what heli writes (its columns and types, distinct run
indices of this sweep, the part's name its first run, outcomes consistent
with their metrics: :mod:`heli.sweep.schema`), and a run claimed by two parts
is claimed by neither. A part that fails is deleted, with a warning, and its
runs are run again; a restored run whose configuration the scenario rules
refuse is recorded as refused (:mod:`heli.sweep.runner` configures every
run). A checkpoint is used by one process at a time: it holds an exclusive
lock (``fcntl.flock``) on ``_lock`` while it runs, and a second
one is a FileError naming the holder's pid.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FileError, HeliError
from ..io.atomic import atomic_open, atomic_path
from ..io.loading import READ_ERRORS, read_json
from ..run.result import SIGNALS
from .schema import arrow_problem, outcomes_problem

__all__ = ["Checkpoint", "checkpoint_dir", "discard", "MANIFEST", "LOCK"]

logger = logging.getLogger(__name__)

MANIFEST = "_sweep.json"
LOCK = "_lock"
#: The part's metadata key of its digest (:func:`_digest`).
_DIGEST = b"heli.sha256"
_METRIC, _TRAJECTORY = "metrics.", "trajectory."
_STATUS = ("status", "field", "message")


def checkpoint_dir(out: str | os.PathLike) -> Path:
    """The checkpoint directory ``heli sweep`` uses for the output ``out``."""
    out = Path(out)
    return out.with_name(out.name + ".parts")


def discard(directory: str | os.PathLike) -> None:
    """Delete a checkpoint directory, once the results it led to are written;
    one another process holds (it resumed the checkpoint since) is its to
    delete, and is left."""
    import fcntl

    try:
        fd = os.open(Path(directory) / LOCK, os.O_RDWR | os.O_NOFOLLOW)
    except FileNotFoundError:
        shutil.rmtree(directory, ignore_errors=True)
        return
    except OSError:
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return
    else:
        shutil.rmtree(directory, ignore_errors=True)
    finally:
        os.close(fd)


def _table(positions: list[int], outcomes: list[dict]):
    """One part: the outcomes of a chunk as a pyarrow Table."""
    import pyarrow as pa

    columns: dict[str, Any] = {"run": pa.array(positions, pa.int64())}
    for name in _STATUS:
        columns[name] = pa.array([o[name] for o in outcomes], pa.string())
    names = list(dict.fromkeys(k for o in outcomes for k in o["metrics"]))
    for name in names:
        columns[_METRIC + name] = pa.array([o["metrics"].get(name, np.nan) for o in outcomes],
                                           pa.float64())
    if any(o["trajectory"] is not None for o in outcomes):
        for signal in SIGNALS:
            cells = [None if o["trajectory"] is None else
                     np.ascontiguousarray(o["trajectory"][signal], dtype=float).ravel()
                     for o in outcomes]
            columns[_TRAJECTORY + signal] = pa.array(cells, pa.list_(pa.float64()))
    table = pa.table(columns)
    return table.replace_schema_metadata({_DIGEST: _digest(table)})


def _digest(table) -> bytes:
    """SHA-256 of a part's column names, types and values (its metadata aside)."""
    import pyarrow as pa
    import pyarrow.compute as pc

    h = hashlib.sha256()
    for name in table.column_names:
        column = table.column(name).combine_chunks()
        listed = pa.types.is_list(column.type)  # its item's name is Parquet's, not ours
        h.update(f"\0{name}\0{f'list<{column.type.value_type}>' if listed else column.type}\0".encode())
        if listed:
            h.update(pc.list_value_length(column).fill_null(-1).to_numpy().tobytes())
            h.update(column.flatten().to_numpy(zero_copy_only=False).tobytes())
        elif pa.types.is_string(column.type) or pa.types.is_large_string(column.type):
            h.update(json.dumps(column.to_pylist()).encode())
        else:
            h.update(column.to_numpy(zero_copy_only=False).tobytes())
    return h.hexdigest().encode()


def _part_problem(table, first: int, runs: int) -> str | None:
    """What makes a part not one heli wrote for this sweep (module docstring), or None."""
    meta = table.schema.metadata or {}
    if meta.get(_DIGEST) != _digest(table):
        return "its contents do not match its digest"
    problem = arrow_problem(table.schema)
    if problem:
        return problem
    names = set(table.column_names)
    metrics = {n[len(_METRIC):] for n in names if n.startswith(_METRIC)}
    trajectories = {n[len(_TRAJECTORY):] for n in names if n.startswith(_TRAJECTORY)}
    other = names - {_METRIC + m for m in metrics} - {_TRAJECTORY + t for t in trajectories}
    if other != {"run", *_STATUS} or trajectories not in (set(), set(SIGNALS)):
        return f"its columns are not a part's: {sorted(names)[:8]}"
    run = table.column("run").to_pylist()
    if not str(table.column("run").type).startswith("int") or None in run:
        return "its run column is not integers"
    if len(set(run)) != len(run) or not all(0 <= r < runs for r in run) or min(run, default=-1) != first:
        return f"its runs {run[:8]} are not distinct runs of this sweep from {first}"
    status = table.column("status").to_pylist()
    if "invalid" in status:
        return "it holds invalid runs, which are never saved"
    return outcomes_problem(status, {m: table.column(_METRIC + m).to_numpy(zero_copy_only=False)
                                     for m in metrics})


def _trajectories(table, k: int) -> dict[str, np.ndarray] | None:
    """Run ``k`` of a part's trajectories (None when it has none)."""
    if _TRAJECTORY + "t" not in table.column_names or not table.column(_TRAJECTORY + "t")[k].is_valid:
        return None
    out = {}
    for signal, names in SIGNALS.items():
        values = table.column(_TRAJECTORY + signal)[k].values.to_numpy(zero_copy_only=False)
        out[signal] = values.reshape(-1, len(names)) if names else values
    return out


def _outcomes(table) -> dict[int, dict]:
    """Run index -> outcome, as :func:`heli.sweep.chunks.run_chunk` returned it."""
    data = {name: table.column(name).to_pylist() for name in ("run", *_STATUS)}
    metrics = [n for n in table.column_names if n.startswith(_METRIC)]
    values = {n: table.column(n).to_numpy() for n in metrics}
    out = {}
    for k, run in enumerate(data["run"]):
        out[run] = {name: data[name][k] for name in _STATUS} | {
            "metrics": {n[len(_METRIC):]: float(values[n][k]) for n in metrics},
            "trajectory": _trajectories(table, k)}
    return out


class Checkpoint:
    """The checkpoint directory of one sweep (see the module docstring).

    ``identity`` (plain JSON data) says which sweep it is. A directory that
    already holds a checkpoint is resumed when ``resume``, and is a FileError
    otherwise (so that nothing done is thrown away unasked), as is one of
    another sweep, and one another process is using. :meth:`close` (or the
    end of a ``with`` block) releases it."""

    def __init__(self, directory: str | os.PathLike, identity: dict[str, Any], resume: bool) -> None:
        self.directory = Path(directory)
        self.identity = json.loads(json.dumps(identity))  # tuples as lists, as read back
        self.runs = int(identity.get("runs", 0))
        self._lock: int | None = None
        where = str(self.directory)
        try:
            os.mkdir(self.directory)  # never renamed over: a concurrent one cannot lose it
            fresh = True
        except FileExistsError:
            fresh = False
        except OSError as e:
            raise FileError(where, f"cannot write {where!r}: {e.strerror or e}") from e
        if not fresh and not self.directory.is_dir():
            raise FileError(where, f"refusing to write {where!r}: it is not a directory")
        try:
            self._hold()
            self._open(fresh, resume)
        except BaseException:
            if fresh and self._lock is not None:  # ours: nothing of it is left
                shutil.rmtree(self.directory, ignore_errors=True)
            self.close()
            raise

    def _hold(self) -> None:
        """Take the directory's lock, or FileError naming the process that holds it."""
        import fcntl

        path = self.directory / LOCK
        where = str(self.directory)
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as e:
            raise FileError(where, f"cannot lock the checkpoint {where!r}: {e.strerror or e}") from e
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise FileError(where, f"the checkpoint {where!r} is in use by process {holder} (another "
                            "heli sweep on the same output?): wait for it to end, or stop it") from None
        self._lock = fd
        with contextlib.suppress(OSError):  # the pid only informs a second process
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())

    def _open(self, fresh: bool, resume: bool) -> None:
        where = str(self.directory)
        manifest = self.directory / MANIFEST
        if not fresh and not resume and (manifest.exists() or self.parts()):
            raise FileError(where, f"{where!r} holds the checkpoint of an interrupted sweep: "
                            "resume it (heli sweep --resume, or resume=True) or delete it")
        if not manifest.exists() and not self.parts():  # new, or its start was cut short
            with atomic_open(manifest, "w") as f:
                json.dump(self.identity, f)
            return
        if read_json(manifest, "sweep checkpoint") != self.identity:
            raise FileError(where, f"{where!r} holds the checkpoint of another sweep (its spec, "
                            "base, n, seed, keep or heli version differ): delete it to start afresh")

    def close(self) -> None:
        """Release the lock (the directory stays)."""
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def __enter__(self) -> Checkpoint:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def parts(self) -> list[Path]:
        return sorted(self.directory.glob("part-*.parquet"))

    def _read(self, part: Path):
        """A part's table, or None (with a warning, the part deleted) if it fails its checks."""
        import pyarrow.parquet as pq

        try:
            first = int(part.name[len("part-"):-len(".parquet")])
            table = pq.read_table(part)
            problem = _part_problem(table, first, self.runs)
        except (HeliError, *READ_ERRORS) as e:
            problem = f"it does not read ({type(e).__name__}: {e})"
        if problem is None:
            return table
        logger.warning("sweep: checkpoint part %s is not merged: %s; its runs are run again", part, problem)
        part.unlink(missing_ok=True)
        return None

    def restore(self) -> dict[int, dict]:
        """Run index -> outcome of every run saved so far in a part that
        passes its checks (the module docstring)."""
        tables = {part: t for part in self.parts() if (t := self._read(part)) is not None}
        claims: dict[int, list[Path]] = {}
        for part, table in tables.items():
            for run in table.column("run").to_pylist():
                claims.setdefault(run, []).append(part)
        twice = {p for owners in claims.values() if len(owners) > 1 for p in owners}
        done: dict[int, dict] = {}
        for part, table in tables.items():
            if part in twice:
                logger.warning("sweep: checkpoint part %s claims runs another part claims too: "
                               "neither is merged; their runs are run again", part)
                part.unlink(missing_ok=True)
            else:
                done.update(_outcomes(table))
        return done

    def save(self, positions: list[int], outcomes: list[dict]) -> None:
        """Save the outcomes of one finished chunk (runs ``positions``)."""
        import pyarrow.parquet as pq

        with atomic_path(self.directory / f"part-{min(positions):09d}.parquet") as tmp:
            pq.write_table(_table(positions, outcomes), tmp)
