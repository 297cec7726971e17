"""Running a plan: every distinct run through the Rust batch rollout
(``heli._core.run_batch``, which releases the interpreter lock), one run per
call on a pool of threads so the progress bar moves run by run and the
longest runs start first."""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Collection, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager

from ..._core import run_batch
from ...io.progress import progress as bar
from ...run.result import Result
from ...run.simulate import _metrics
from ..planning.plan import Run

__all__ = ["run_all", "progress", "to_result"]

logger = logging.getLogger(__name__)


def to_result(run: Run, raw: dict) -> Result:
    """A batch outcome as a :class:`heli.Result` (diverged metrics None-d by
    :func:`heli.run.simulate._metrics`, as :func:`heli.simulate` does)."""
    if raw["status"] == "invalid":  # the plan's scenarios are validated: a bug if reached
        raise RuntimeError(f"{run.id}: {raw.get('field')}: {raw.get('message')}")
    return Result(scenario=run.scenario, metrics=_metrics(raw["metrics"]), **raw["trajectory"])


@contextmanager
def progress(total: int, desc: str, unit: str, enabled: bool | None = None
             ) -> Iterator[Callable[[int], None]]:
    """``update(k)`` of a tqdm bar on stderr, shown only when ``enabled``
    (:func:`heli.io.progress.progress`; the bar goes once done)."""
    with bar(total, desc, unit, enabled, leave=False) as update:
        yield update


def _one(run: Run) -> tuple[dict, float]:
    start = time.perf_counter()
    raw = run_batch([run.scenario.to_json()], trajectories=True, workers=1)[0]
    return raw, time.perf_counter() - start


def run_all(runs: Iterable[Run], on_result: Callable[[Run, Result, float], None],
            workers: int | None = None, show_progress: bool | None = None,
            first: Collection[str] = ()) -> None:
    """Simulate every run on ``workers`` threads (default: every core), the
    runs named in ``first`` first, longest first within each group;
    ``on_result(run, result, seconds)`` is called in this thread as each one
    finishes, so it can reduce the trajectory and let it go."""
    todo = sorted(runs, key=lambda r: (r.id not in first, -r.cost))
    workers = workers or os.cpu_count() or 1
    with progress(len(todo), "simulating", "run", show_progress) as update, \
            ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_one, run): run for run in todo}
        try:
            for future in as_completed(futures):
                # popped, so that a finished run's trajectory is let go once
                # on_result has reduced it (every future held its own to the end)
                run = futures.pop(future)
                raw, seconds = future.result()
                del future
                logger.debug("simulated %s in %.3g s", run.id, seconds)
                on_result(run, to_result(run, raw), seconds)
                update(1)
        finally:
            for pending in futures:
                pending.cancel()
