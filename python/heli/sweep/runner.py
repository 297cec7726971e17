"""``sweep``: plan the runs, configure each, send them in chunks to the Rust
batch rollout (here, or on any ``concurrent.futures.Executor``) and gather
one row per run."""

from __future__ import annotations

import json
import logging
import os
import time
import warnings
from collections import Counter
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from typing import TYPE_CHECKING, Any, Literal, cast, overload

from ..config import Scenario
from ..config.coerce import seed_of
from ..run.diagnostics import fault_never_happens
from ..errors import ConfigError, HeliError, SuspiciousSettingWarning
from ..io.extras import require
from ..io.progress import progress as bar
from ..io.progress import wanted
from .checkpoint import Checkpoint
from .chunks import invalid, run_chunk
from .plan import MAX_RUNS, Plan, configure, normalise, plan
from .schema import chunk_problem
from .table import describe, to_dataset, to_frame

if TYPE_CHECKING:  # the [sweep] extra's, imported only when a sweep runs
    import pandas
    import xarray

__all__ = ["sweep", "DEFAULT_CHUNK_SIZE"]

#: Runs per chunk (one run_batch call) unless told: large enough to keep the
#: rayon pool of a chunk busy and the per-call overhead small, small enough
#: for a smooth progress bar and balanced executors.
DEFAULT_CHUNK_SIZE = 8

logger = logging.getLogger(__name__)

# Chunks in flight per executor, at most: bounds the memory held by
# submitted JSON and returned rows while keeping every worker fed.
_IN_FLIGHT = 64


def _positive(name: str, value: Any) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(name, value, f"{name} must be an integer >= 1, got {value!r}")
    return value


def _chunks(base: Scenario, runs: Plan, size: int, outcomes: list,
            update: Callable[[int], None], no_fault: list[int]) -> Iterator[tuple[list[int], list[str]]]:
    """(run positions, JSON scenarios) of each chunk, configured lazily so that
    only the chunks in flight are held; a configuration the scenario rules
    refuse is recorded in ``outcomes`` as an invalid run and not sent; runs
    whose outcome is already known are skipped once configured (a restored
    outcome of a run the rules refuse is replaced by the refusal). The runs that end before
    their fault are added to ``no_fault``."""
    for start in range(0, len(runs), size):
        positions, jsons = [], []
        for k in range(start, min(start + size, len(runs))):
            restored = outcomes[k] is not None  # from a checkpoint: configured again, not run
            try:
                scenario = configure(base, runs[k].values)
            except ConfigError as e:
                if restored:  # a part claims a run that was never run: it is not taken
                    logger.warning("sweep: run %d restored from the checkpoint is invalid (%s): its "
                                   "saved outcome is dropped", k, e.message)
                outcomes[k] = invalid(e.field, e.message)
                update(0 if restored else 1)
                continue
            if restored:
                continue
            if fault_never_happens(scenario):
                no_fault.append(k)
            jsons.append(scenario.to_json())
            positions.append(k)
        if jsons:
            logger.debug("sweep: chunk of runs %d..%d configured", positions[0], positions[-1])
            yield positions, jsons


def _gather(chunks: Iterator[tuple[list[int], list[str]]], executor: Executor | None,
            trajectories: bool, workers: int | None, outcomes: list,
            update: Callable[[int], None], store: Checkpoint | None = None) -> None:
    """Run every chunk, here or on ``executor`` (at most ``_IN_FLIGHT`` chunks
    submitted at a time), writing each run's outcome at its position and, with
    a checkpoint, saving each chunk as it finishes."""
    def record(positions: list[int], results: list[dict]) -> None:
        if store is not None:
            store.save(positions, results)
        for k, result in zip(positions, results):
            outcomes[k] = result
        update(len(positions))

    if executor is None:
        for positions, jsons in chunks:
            record(positions, run_chunk(jsons, trajectories, workers))
        return
    pending: dict[Future, list[int]] = {}
    try:
        while True:
            for positions, jsons in chunks:
                pending[executor.submit(run_chunk, jsons, trajectories, workers)] = positions
                if len(pending) >= _IN_FLIGHT:
                    break
            if not pending:
                return
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                positions = pending.pop(future)
                record(positions, _checked(future.result(), positions, trajectories, executor))
    except KeyboardInterrupt:
        # Ctrl-C reaches this thread only: stop the batches running on this
        # process's other threads too (a thread pool), within a few ms.
        from .._core import cancel_batches

        cancel_batches()
        raise
    finally:
        for future in pending:
            future.cancel()


def _sizes(chunk_size: Any, workers: Any, executor: Any) -> tuple[int, int | None]:
    """The checked chunk size and threads per chunk (1 on an executor unless told)."""
    size = _positive("chunk_size", chunk_size)
    if size is None:
        raise ConfigError("chunk_size", None, "chunk_size must be an integer >= 1, got None")
    workers = _positive("workers", workers)
    if executor is not None and not isinstance(executor, Executor):
        raise ConfigError("executor", executor,
                          f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}")
    if workers is None and executor is not None:
        workers = 1  # the executor supplies the parallelism; do not oversubscribe its cores
    return size, workers


def _check_resume(resume: Any, checkpoint: Any) -> None:
    if not isinstance(resume, bool):
        raise ConfigError("resume", resume, f"resume must be True or False, got {resume!r}")
    if resume and checkpoint is None:
        raise ConfigError("resume", resume, "resume=True needs checkpoint=DIR, the directory of the "
                          "interrupted sweep's checkpoint")


def _checked(results: Any, positions: list[int], trajectories: bool, executor: Executor) -> list[dict]:
    """An executor's results for the runs at ``positions``, if they are what
    :func:`heli.sweep.chunks.run_chunk` returns; else a HeliError saying what they are."""
    problem = chunk_problem(results, len(positions), trajectories)
    if problem is not None:
        raise HeliError(f"sweep: {type(executor).__name__} returned, for runs {positions[0]}..{positions[-1]}, "
                        f"what is not their outcomes: {problem} (does it run heli.sweep.chunks.run_chunk?)")
    return results


@overload
def sweep(base: Scenario, vary: Mapping[str, Any], n: int | None = None, seed: int = 0,
          executor: Executor | None = None, keep: Literal["metrics"] = "metrics",
          chunk_size: int = DEFAULT_CHUNK_SIZE, workers: int | None = None,
          progress: bool = False, checkpoint: str | os.PathLike | None = None,
          resume: bool = False, max_runs: int = MAX_RUNS) -> pandas.DataFrame: ...
@overload
def sweep(base: Scenario, vary: Mapping[str, Any], n: int | None = None, seed: int = 0,
          executor: Executor | None = None, *, keep: Literal["trajectories"],
          chunk_size: int = DEFAULT_CHUNK_SIZE, workers: int | None = None,
          progress: bool = False, checkpoint: str | os.PathLike | None = None,
          resume: bool = False, max_runs: int = MAX_RUNS) -> xarray.Dataset: ...
@overload
def sweep(base: Scenario, vary: Mapping[str, Any], n: int | None = None, seed: int = 0,
          executor: Executor | None = None, keep: str = "metrics",
          chunk_size: int = DEFAULT_CHUNK_SIZE, workers: int | None = None,
          progress: bool = False, checkpoint: str | os.PathLike | None = None,
          resume: bool = False, max_runs: int = MAX_RUNS) -> pandas.DataFrame | xarray.Dataset: ...
def sweep(base: Scenario, vary: Mapping[str, Any], n: int | None = None, seed: int = 0,
          executor: Executor | None = None, keep: str = "metrics",
          chunk_size: int = DEFAULT_CHUNK_SIZE, workers: int | None = None,
          progress: bool = False, checkpoint: str | os.PathLike | None = None,
          resume: bool = False, max_runs: int = MAX_RUNS) -> pandas.DataFrame | xarray.Dataset:
    """Run ``base`` with the dotted paths of ``vary`` set, once per run.

    ``vary`` maps a path (``"observer.r1"``, ``"fault.lam[0]"`` for one channel)
    to a list of values (a grid axis; several lists make the full grid) or a
    distribution (:func:`uniform`, :func:`normal`, :func:`log_uniform`,
    :func:`choice`, or the spec-file table ``{"uniform": [lo, hi]}``), drawn
    ``n`` times per grid point. Run ``i`` draws from a seed derived from
    ``(seed, i)`` (see :mod:`heli.sweep.plan`), so results are bit-identical
    whatever ``executor``, ``workers`` or ``chunk_size``.

    ``executor`` (any ``concurrent.futures.Executor``: processes, a Dask
    client's ``get_executor()``, ...) runs the chunks of ``chunk_size`` runs,
    each one ``run_batch`` call on ``workers`` threads; by default all cores
    when running here and 1 per chunk on an executor. A drawn configuration
    that is invalid, and a run that diverges, is a row with its status and
    message; neither stops the sweep. ``progress=True``: a tqdm bar on stderr
    (runs done, runs/s, time left); off by default.

    ``checkpoint``: a directory where each chunk's outcomes are saved as it
    finishes (:mod:`heli.sweep.checkpoint`). If it already holds this sweep's
    checkpoint, ``resume=True`` runs only the runs missing from it, and the
    result is bit-identical to an uninterrupted sweep's; without ``resume``
    an existing checkpoint is a FileError, and ``resume=True`` without a
    ``checkpoint`` a ConfigError. The directory is left in place:
    delete it (:func:`heli.sweep.checkpoint.discard`) once the result is saved.

    The runs are counted before any is made: more than ``max_runs`` (default
    :data:`heli.sweep.plan.MAX_RUNS`, 10**6) is a ConfigError naming the count;
    each run's draws are made when its chunk is configured.

    Parameters
    ----------
    base : Scenario
        Every run is ``base`` with the paths of ``vary`` set.
    vary : Mapping of str to list or distribution
        Dotted path -> grid axis or distribution (above).
    n : int, optional
        Draws per grid point; by default one (a grid alone).
    seed : int, optional
        The sweep's seed; run ``i`` draws from ``(seed, i)``.
    executor : concurrent.futures.Executor, optional
        Where the chunks run; by default here.
    keep : {"metrics", "trajectories"}, optional
        One row of metrics per run, or the trajectories too.
    chunk_size : int, optional
        Runs per ``run_batch`` call.
    workers : int, optional
        Threads per chunk.
    progress : bool, optional
        A tqdm bar on stderr (off by default).
    checkpoint : str or os.PathLike, optional
        A directory for each chunk's outcomes (above).
    resume : bool, optional
        Run only the runs missing from ``checkpoint``.
    max_runs : int, optional
        The most runs a sweep may plan.

    Returns
    -------
    pandas.DataFrame or xarray.Dataset
        A DataFrame, one row per run (:mod:`heli.sweep.table`), or with
        ``keep="trajectories"`` an xarray Dataset that also holds each run's
        records at the scenario's ``simulation.record_dt``.

    Raises
    ------
    ConfigError
        A bad argument, an unknown path, or more runs than ``max_runs``.
    MissingDependencyError
        pandas (or xarray, pyarrow) is not installed (the ``[sweep]`` extra).
    FileError
        ``checkpoint`` holds another sweep's, or this one's without ``resume``.
    """
    if not isinstance(base, Scenario):
        raise ConfigError("base", base, f"base must be a heli.Scenario, got {type(base).__name__}")
    if keep not in ("metrics", "trajectories"):
        raise ConfigError("keep", keep, f"keep must be 'metrics' or 'trajectories', got {keep!r}")
    # the tables the results go into, before anything runs
    require("heli.sweep", "sweep", "pandas", *(("xarray",) if keep == "trajectories" else ()),
            *(("pyarrow",) if checkpoint is not None else ()))  # a checkpoint's parts are Parquet
    chunk_size, workers = _sizes(chunk_size, workers, executor)
    progress, seed = wanted("progress", progress), seed_of("seed", seed)
    _check_resume(resume, checkpoint)
    specs = normalise(base, vary)
    trajectories = keep == "trajectories"
    if trajectories and any(p.startswith("simulation.record_dt") for p in specs):
        raise ConfigError("simulation.record_dt", vary.get("simulation.record_dt"),
                          "keep='trajectories' needs one time grid: simulation.record_dt cannot be swept")
    runs = plan(specs, n, seed, max_runs)
    info = describe(base, specs, n, seed)

    outcomes: list[dict | None] = [None] * len(runs)
    store = None
    if checkpoint is not None:
        store = Checkpoint(checkpoint, {"sweep": json.loads(info), "keep": keep, "runs": len(runs)},
                           resume)
    try:
        if store is not None:
            for k, outcome in store.restore().items():
                outcomes[k] = outcome
        _run_all(base, runs, chunk_size, outcomes, executor, trajectories, workers, progress, store,
                 checkpoint)
    finally:
        if store is not None:
            store.close()
    build = to_dataset if trajectories else to_frame
    return build(list(runs), cast(list[dict], outcomes), list(specs), info)  # every run has its outcome now


def _run_all(base: Scenario, runs: Plan, chunk_size: int, outcomes: list, executor: Executor | None,
             trajectories: bool, workers: int | None, progress: bool | None, store: Checkpoint | None,
             checkpoint: Any) -> None:
    """Every run whose outcome is not known yet, chunk by chunk, with a progress bar."""
    restored = sum(o is not None for o in outcomes)
    logger.info("sweep: %d runs of %s in chunks of %d%s%s", len(runs), base.name or "the base",
                chunk_size, "" if executor is None else f" on {type(executor).__name__}",
                f", {restored} restored from {checkpoint}" if restored else "")
    no_fault: list[int] = []
    start = time.perf_counter()
    with bar(len(runs), "sweep", "run", progress) as update:
        update(restored)
        chunks = _chunks(base, runs, chunk_size, outcomes, update, no_fault)
        _gather(chunks, executor, trajectories, workers, outcomes, update, store)
    statuses = Counter(o["status"] for o in outcomes if o is not None)
    logger.info("sweep: done in %.3g s wall: %s", time.perf_counter() - start,
                ", ".join(f"{statuses.get(k, 0)} {k}" for k in ("ok", "diverged", "invalid")))
    if no_fault:
        warnings.warn(f"sweep: {len(no_fault)} of {len(runs)} runs end at or before their fault.Tf "
                      f"(the first: run {no_fault[0]}): their fault never happens",
                      SuspiciousSettingWarning, stacklevel=3)
