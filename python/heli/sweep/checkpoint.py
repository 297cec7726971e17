"""Checkpoints of a sweep: the outcomes of each chunk, saved as soon as the
chunk finishes, so that an interrupted sweep resumes with only its missing
runs and gives the table it would have given uninterrupted.

A checkpoint is a directory (``heli sweep`` puts it beside the output:
``r.parquet.parts/``), a Parquet dataset of part files::

    _sweep.json                 which sweep: its description (base, vary, n, seed,
                                version), keep and the run count
    part-000000016.parquet      one chunk, from run 16: run, status, field, message,
                                metrics.<name> (float64) and, with trajectories,
                                trajectory.<signal> (list<double>, row-major)

Every file is written whole (:mod:`heli.io.atomic`), so a crash at any instant
leaves complete parts only. ``pandas.read_parquet(directory)`` reads the
runs done so far (files starting with "_" are not part of the dataset). Runs
refused before running (invalid configurations) are not stored: they are
decided again, identically, on resume.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from ..io.atomic import atomic_path
from ..errors import FileError
from ..io.loading import reading
from ..run.result import SIGNALS

__all__ = ["Checkpoint", "checkpoint_dir", "discard", "MANIFEST"]

MANIFEST = "_sweep.json"
_METRIC, _TRAJECTORY = "metrics.", "trajectory."
_STATUS = ("status", "field", "message")


def checkpoint_dir(out: str | os.PathLike) -> Path:
    """The checkpoint directory ``heli sweep`` uses for the output ``out``."""
    out = Path(out)
    return out.with_name(out.name + ".parts")


def discard(directory: str | os.PathLike) -> None:
    """Delete a checkpoint directory, once the results it led to are written."""
    shutil.rmtree(directory, ignore_errors=True)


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
    return pa.table(columns)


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
    another sweep."""

    def __init__(self, directory: str | os.PathLike, identity: dict[str, Any], resume: bool) -> None:
        self.directory = Path(directory)
        identity = json.loads(json.dumps(identity))  # tuples as lists, as read back
        where = str(self.directory)
        if not self.directory.exists():
            with atomic_path(self.directory, directory=True) as tmp, \
                    open(tmp / MANIFEST, "w") as f:
                json.dump(identity, f)
            return
        if not resume:
            raise FileError(where, f"{where!r} holds the checkpoint of an interrupted sweep: "
                            "resume it (heli sweep --resume, or resume=True) or delete it")
        with reading(self.directory / MANIFEST, "sweep checkpoint"), \
                open(self.directory / MANIFEST) as f:
            stored = json.load(f)
        if stored != identity:
            raise FileError(where, f"{where!r} holds the checkpoint of another sweep (its spec, "
                            "base, n, seed, keep or heli version differ): delete it to start afresh")

    def parts(self) -> list[Path]:
        return sorted(self.directory.glob("part-*.parquet"))

    def restore(self) -> dict[int, dict]:
        """Run index -> outcome of every run saved so far."""
        import pyarrow.parquet as pq

        done: dict[int, dict] = {}
        for part in self.parts():
            with reading(part, "sweep checkpoint part"):
                done.update(_outcomes(pq.read_table(part)))
        return done

    def save(self, positions: list[int], outcomes: list[dict]) -> None:
        """Save the outcomes of one finished chunk (runs ``positions``)."""
        import pyarrow.parquet as pq

        with atomic_path(self.directory / f"part-{min(positions):09d}.parquet") as tmp:
            pq.write_table(_table(positions, outcomes), tmp)
