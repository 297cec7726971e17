"""The pool the in-process families run in: WORKERS spawned processes, one
try at a time each, with a time budget per try, so that a crash or a hang
costs one worker, never the probe."""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import multiprocessing.connection
import signal
import time
import traceback
from collections import deque
from importlib import import_module
from pathlib import Path

WORKERS = 2

#: Task kind -> "module:function" of the family that runs it (worker side).
TASKS = {"fuzz": "config:task_fuzz", "toml": "config:task_toml", "file": "corrupted:task_file",
         "paths": "paths:task_paths", "quanser": "quanser:task_quanser",
         "special": "special:task_special", "hostile": "hostile:task_hostile",
         "writes": "writes:task_writes", "tamper": "tamper:task_tamper", "misuse": "misuse:task_misuse"}


def task(kind: str):
    module, function = TASKS[kind].split(":")
    return getattr(import_module(f"{__package__}.{module}"), function)


def _serve(conn, tmp: str) -> None:
    import warnings

    warnings.simplefilter("ignore")
    tmp_path = Path(tmp)
    tmp_path.mkdir(parents=True, exist_ok=True)
    import heli  # noqa: F401 - imported once per worker

    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        kind, payload = msg
        try:
            out = task(kind)(payload, tmp_path)
        except BaseException as e:  # noqa: BLE001 - every exception is an outcome
            out = ("crash", f"{type(e).__module__}.{type(e).__name__}: "
                   + traceback.format_exc(limit=8))
        conn.send(out)


class Pool:
    """WORKERS spawned processes, one try at a time each, with a budget per try."""

    def __init__(self, tmp: Path, workers: int = WORKERS) -> None:
        self.ctx = mp.get_context("spawn")
        self.tmp, self.workers, self.serial = tmp, workers, 0
        self.slots = [self._start() for _ in range(workers)]

    def _start(self):
        self.serial += 1
        parent, child = self.ctx.Pipe()
        p = self.ctx.Process(target=_serve, args=(child, str(self.tmp / f"w{self.serial}")), daemon=True)
        p.start()
        child.close()
        return p, parent

    def run(self, kind: str, payloads: list, budget: float) -> list[tuple[str, str]]:
        results: list = [None] * len(payloads)
        todo = deque(enumerate(payloads))
        busy: dict[int, tuple[int, float]] = {}
        while todo or busy:
            for w in range(self.workers):
                if w not in busy and todo:
                    i, payload = todo.popleft()
                    self.slots[w][1].send((kind, payload))
                    busy[w] = (i, time.monotonic() + budget)
            nearest = min(d for _, d in busy.values())
            waitables = [self.slots[w][1] for w in busy] + [self.slots[w][0].sentinel for w in busy]
            mp.connection.wait(waitables, timeout=max(0.0, nearest - time.monotonic()))
            for w, (i, deadline) in list(busy.items()):
                proc, conn = self.slots[w]
                if conn.poll():
                    try:
                        results[i] = conn.recv()
                    except (EOFError, OSError):
                        proc.join(5)
                        results[i] = ("crash", f"worker died mid-reply, exit code {proc.exitcode}")
                        self.slots[w] = self._start()
                    del busy[w]
                elif not proc.is_alive():
                    proc.join()
                    code = proc.exitcode
                    what = f"signal {signal.Signals(-code).name}" if code and code < 0 else f"exit {code}"
                    results[i] = ("crash", f"worker process died: {what}")
                    self.slots[w] = self._start()
                    del busy[w]
                elif time.monotonic() > deadline:
                    proc.kill()
                    proc.join()
                    results[i] = ("hang", f"over its {budget:g} s budget")
                    self.slots[w] = self._start()
                    del busy[w]
        return results

    def close(self) -> None:
        for proc, conn in self.slots:
            with contextlib.suppress(OSError):
                conn.send(None)
        for proc, _ in self.slots:
            proc.join(5)
            if proc.is_alive():
                proc.kill()
                proc.join()

