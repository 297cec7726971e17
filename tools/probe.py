#!/usr/bin/env python
"""Probe heli as a careless user and an attacker would: bad configurations,
bad and damaged files, signals and kills, a Quanser card whose writes fail.
Prints one Markdown table (and writes it to ``--out``), then every try that
was not clean, with its input and traceback.

    python tools/probe.py [--quick] [--out probe.md] [--seed 0]

Seeded (``--seed``; every probe draws from its own ``random.Random``), bounded
(a time budget per try; about 80 s in all on the shared 2-core VM;
``--quick`` runs about a tenth of the tries). Nothing here changes heli: it
only calls the public API and the command line, in temporary directories.

Outcome of a try (the columns of the table)
-------------------------------------------
clean
    a ``heli.HeliError`` whose message names the field (``ConfigError.field``
    in the message) or the file; or a correct outcome: an ok run whose metrics
    and trajectories are finite, a run reported diverged with its reason, a
    corrupted file that loads only where the corruption missed the data (the
    loaded content is compared with the original), a stop that left the
    machine safe.
wrong-silent
    succeeded but wrong: a damaged file loaded as if intact with other
    content, an ok run with non-finite metrics, a scenario or result that
    does not round-trip through its file, motors live (not 0 V and disabled)
    after a stop, a failed safe stop not reported (or a successful one
    reported failed), a file written outside the output directory, an
    existing file changed by a refused command.
crash
    any other exception (including a HeliError that names neither the field
    nor the file, and a Rust panic), or a process killed by a signal we did
    not send, or a wrong exit status with a traceback.
hang
    over the try's time budget (the worker or subprocess is killed).
data lost
    a log, sweep or result unreadable, or missing completed work, beyond
    what the docs promise: a ``kill -9`` of ``heli run`` losing more than the
    log's flush interval (docs/realtime.md: 0.1 s; we allow 0.05 s of
    measurement slack for the start-up and a stalled VM), a log missing rows
    after a graceful stop, a corrupted log losing frames *before* the first
    damaged byte, sweep chunks saved before a kill that are gone afterwards,
    a ``--resume`` that cannot finish, a saved valid scenario or result that
    does not load.

The probes
----------
config fuzz
    Random override sets (1-3 dotted keys: every leaf of the scenario dict but
    ``simulation.max_steps``, plus a few unknown or table keys) on seven
    presets, applied with ``heli.preset(p).with_(SHORT).with_(overrides)``,
    where SHORT sets ``t_end = 0.05`` s and ``max_steps = 20000``, so a valid
    configuration cannot run long. Values: half the time the current value
    scaled by 0, 0.1, 0.5, 2, 10 or -1; else NaN, +-inf, 10**400, huge and
    negative numbers, wrong types, words, strings such as "../x", lists of
    wrong length, nested lists, tables. Valid ones are simulated
    (``heli.simulate``): ok needs finite metrics (None only where a metric
    has no samples) and finite trajectories; diverged needs its reason. Then
    the scenario goes through ``Scenario.save`` / ``heli.load_scenario`` and
    the result through ``Result.save`` / ``heli.load_result``: both must
    come back equal. Every try runs in a pool of 2 worker processes with a
    budget of 30 s, so a hang or a segfault is counted, not fatal.
random TOML
    Files for ``heli.load_scenario``: random tables of scenario-like sections
    and keys (``tomli_w``), random text, TOML-ish lines, random bytes, and
    mutations of a real saved scenario (lines dropped, duplicated, values
    replaced, truncated). Loading must give a scenario (which must round-trip)
    or a HeliError naming the file.
corrupted result / log / sweep parquet
    A saved result (``Result.save``), a real-time log (``heli run
    exp_b_proposed --backend virtual --duration 1``) and a sweep table (the
    sweep below, ``heli sweep``), truncated at a random length, with 1-8
    random bytes flipped, a random range zeroed, or garbage appended; then
    ``heli.load_result`` / ``heli.realtime.load_log`` / ``heli.sweep.load``.
    Clean: a HeliError naming the file, or a load equal to the original. For
    the log, whose reader by design keeps the frames before the damage, a
    load is clean when its rows are whole original frames in order, every
    frame before the first damaged byte is there, the header and end record
    are the original ones, and any loss is visible (``intact`` False or no
    end record).
output paths
    ``heli simulate FILE --out DIR`` with unsafe scenario names ("../x",
    absolute paths, "..", NUL, long, random) or file stems: no file may
    appear outside DIR. ``heli run --log EXISTING`` with bad options (with
    and without ``--force``): a refused run must leave the file's bytes.
heli run SIGINT / SIGTERM / SIGKILL
    ``heli run exp_b_proposed --backend virtual --duration 1.5 --log L`` in a
    subprocess, the signal at a random instant from start-up to the end (a
    third of the SIGINT/SIGTERM tries send a second signal shortly after).
    SIGINT/SIGTERM: no log (stopped before the run began, nothing touched) or
    a log whose end record says 0 V and disabled, all its periods' rows, and
    the exit status of its reason (130, 143; 0 completed; 2 error).
    SIGKILL: the log, if any, loads, and the time between its last row and
    the kill is at most the flush interval (+ 0.05 s slack).
heli sweep SIGKILL + --resume
    A 12-run spec (ok, diverged and invalid rows, chunks of 2, one thread):
    an uninterrupted reference, then ``heli sweep`` killed with SIGKILL at a
    random instant while the checkpoint directory is watched, then
    ``--resume``. Every part seen before the kill must survive and read, the
    resume must exit 0 and its table equal the reference exactly (values,
    dtypes, attrs).
Quanser double, failing writes
    ``tests/quanser_double`` on ``sys.path``, ``_device.install(...)``, then
    ``heli.realtime.run(s, QuanserAero2("0"), ...)`` (0.6 s, 500 Hz, watchdog
    0.05-0.2 s); from a random period on, the next n analog, m digital and k
    LED writes fail (n, m in 0-5 or inf). Right after the run and 0.2 s later
    the card's outputs must be 0 V and disabled (motors live =
    wrong-silent); a failed write must make the run raise a HeliError, a
    SafeStopError exactly when the stop record has errors; the stop record
    must be true to the card's history (0 V confirmed only if it was
    written, a failed stop left to the watchdog, whose expiry state must be
    on the outputs); retries as documented (3 tries); the log must load with
    the same stop record.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import math
import multiprocessing as mp
import multiprocessing.connection
import os
import platform
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from collections import Counter, deque
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOUBLE = ROOT / "tests" / "quanser_double"
sys.path.insert(0, str(ROOT / "tests"))
from scenario_paths import get, leaves, near  # noqa: E402 - the fuzz test's, shared
CATEGORIES = ("clean", "wrong-silent", "crash", "hang", "data lost")
#: Tries per probe (full run); --quick runs about a tenth (at least 1-2).
TRIES = {"config fuzz": 2240, "random TOML": 600, "corrupted result (.npz)": 200,
         "corrupted log (.helilog)": 200, "corrupted sweep (.parquet)": 200, "output paths": 60,
         "heli run SIGINT": 10, "heli run SIGTERM": 10, "heli run SIGKILL": 10,
         "heli sweep SIGKILL + --resume": 6, "Quanser double, failing writes": 30}
QUICK = {"config fuzz": 224, "random TOML": 60, "corrupted result (.npz)": 20,
         "corrupted log (.helilog)": 20, "corrupted sweep (.parquet)": 20, "output paths": 8,
         "heli run SIGINT": 2, "heli run SIGTERM": 2, "heli run SIGKILL": 2,
         "heli sweep SIGKILL + --resume": 1, "Quanser double, failing writes": 4}
#: Per-try budgets, s (a try over its budget is a hang).
BUDGET = {"fuzz": 30.0, "toml": 20.0, "file": 20.0, "paths": 30.0, "quanser": 30.0}
WORKERS = 2

SHORT = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.max_steps": 20_000}
PRESETS = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation", "exp_b_proposed",
           "case_b_proposed_measured", "case_4_1", "exp_c_proposed_measured")
TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
RUN_DURATION = 1.5          # s, heli run under signals
KILL_SLACK = 0.05           # s, measurement slack on the kill -9 loss
SWEEP_SPEC = """\
description = "probe: kill -9 and --resume"
base = "case_b_proposed"
n = 4
seed = 3
chunk_size = 2

[set]
"simulation.t_end" = 1.0
"fault.Tf" = 0.5

[vary]
"observer.r1" = [0.08, 0.8, 1.8]
"observer.P11" = { normal = [300.0, 300.0] }
"simulation.divergence_limit" = { choice = [1000.0, 0.05] }
"""


def short(text: object, n: int = 300) -> str:
    s = str(text)
    return s if len(s) <= n else s[: n - 20] + " ... " + s[-15:]


def same(a, b) -> bool:
    """Deep equality with NaN == NaN (dicts, lists, tuples, numbers, arrays)."""
    import numpy as np

    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if a.dtype.kind in "fc":
            return bool(np.array_equal(a, b, equal_nan=True))
        return bool(np.array_equal(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


# ============================================================================================
# Worker side: each task returns (category, note)
# ============================================================================================

def _names_key(e, keys) -> bool:
    """The rule of tests/test_fuzz.py: the error's field is in its message or
    is one of the keys set (or, for an error without a field, a key is named)."""
    field = getattr(e, "field", None)
    msg = str(e)
    if field is not None:
        return bool(field) and field in msg or field in keys
    return any(k.split("[")[0] in msg for k in keys if k)


def _check_result(r) -> tuple[str, str] | None:
    """None if the result is sane, else (category, why)."""
    import numpy as np

    import heli

    if r.status == "diverged":
        if not r.metrics.get("diverged_reason") or not (r.divergence or "").startswith("diverged at t = "):
            return "wrong-silent", f"diverged without a reason: {r.divergence!r} {r.metrics.get('diverged_reason')!r}"
        return None
    if r.status != "ok":
        return "wrong-silent", f"status {r.status!r}"
    for name in heli.run.result.METRIC_NAMES:
        v = r.metrics.get(name)
        vals = v if isinstance(v, list) else [v]
        if not all(x is None or (isinstance(x, (int, float)) and math.isfinite(x)) for x in vals):
            return "wrong-silent", f"ok run with metric {name} = {v!r}"
    for name in ("t", "x", "x_hat", "x_d", "u", "u_applied", "y_f", "lambda_hat", "zeta_hat"):
        a = np.asarray(getattr(r, name))
        if a.size and not np.isfinite(a).all():
            return "wrong-silent", f"ok run with non-finite {name}"
    return None


def _save_load(save, load, what: str):
    """``load()`` after ``save()``, or the (outcome, detail) of the failure:
    a save that fails is a crash, a saved file that does not load lost data."""
    try:
        save()
    except Exception as e:  # noqa: BLE001
        return None, ("crash", f"{what} cannot be saved: {type(e).__name__}: {e}")
    try:
        return load(), None
    except Exception as e:  # noqa: BLE001
        return None, ("data lost", f"{what}, once saved, does not load: {type(e).__name__}: {e}")


def _roundtrip(s, r, tmp: Path) -> tuple[str, str] | None:
    import heli

    path = tmp / "s.toml"
    back, failed = _save_load(lambda: s.save(path), lambda: heli.load_scenario(path), "a valid scenario")
    if failed:
        return failed
    if not same(back.to_dict(), s.to_dict()):
        return "wrong-silent", "the scenario does not round-trip through its TOML file"
    if r is None:
        return None
    rp = tmp / "r.npz"
    rb, failed = _save_load(lambda: r.save(rp), lambda: heli.load_result(rp), "a result")
    if failed:
        return failed
    for name in ("t", "x", "x_hat", "x_d", "u", "u_applied", "y_f", "lambda_hat", "zeta_hat"):
        if not same(getattr(rb, name), getattr(r, name)):
            return "wrong-silent", f"result {name} does not round-trip through .npz"
    if not same(rb.metrics, r.metrics) or rb.status != r.status:
        return "wrong-silent", "result metrics/status do not round-trip through .npz"
    return None


def task_fuzz(payload, tmp: Path):
    import heli

    preset, overrides = payload
    base = heli.preset(preset).with_(SHORT)
    try:
        s = base.with_(overrides)
    except heli.HeliError as e:
        if _names_key(e, list(overrides)):
            return "clean", "refused"
        return "crash", f"{type(e).__name__} naming no field: {e}"
    try:
        r = heli.simulate(s)
    except heli.HeliError as e:
        if _names_key(e, list(overrides)):
            return "clean", f"simulate refused ({type(e).__name__})"
        return "crash", f"simulate: {type(e).__name__} naming no field: {e}"
    bad = _check_result(r) or _roundtrip(s, r, tmp)
    return bad if bad else ("clean", r.status)


def task_toml(payload, tmp: Path):
    import heli

    path = tmp / "s.toml"
    path.write_bytes(payload)
    try:
        s = heli.load_scenario(path)
    except heli.HeliError as e:
        if str(path) in str(e) or path.name in str(e):
            return "clean", type(e).__name__
        return "crash", f"{type(e).__name__} not naming the file: {e}"
    bad = _roundtrip(s, None, tmp)
    return bad if bad else ("clean", "loaded")


_ORIGINALS: dict = {}


def _original(kind: str, path: str):
    key = (kind, path)
    if key not in _ORIGINALS:
        if kind == "npz":
            import heli
            _ORIGINALS[key] = heli.load_result(path)
        elif kind == "parquet":
            import heli.sweep as hs
            _ORIGINALS[key] = hs.load(path)
        else:
            _ORIGINALS[key] = _log_frames(Path(path).read_bytes())
    return _ORIGINALS[key]


def _log_frames(data: bytes):
    """[(kind, start, end, payload)] of a log's bytes (docs/realtime.md)."""
    import struct

    frames, pos = [], 8
    while pos + 9 <= len(data):
        kind, length, _ = struct.unpack_from("<cII", data, pos)
        end = pos + 9 + length
        frames.append((kind, pos, end, data[pos + 9:end]))
        pos = end
    return frames


def _first_change(a: bytes, b: bytes) -> int | None:
    n = min(len(a), len(b))
    for i in range(n):
        if a[i] != b[i]:
            return i
    return None if len(a) == len(b) else n


def task_file(payload, tmp: Path):
    kind, original, damage, data = payload
    path = tmp / ("bad" + Path(original).suffix)
    path.write_bytes(data)
    try:
        if kind == "npz":
            return _judge_npz(original, path)
        if kind == "parquet":
            return _judge_parquet(original, path)
        return _judge_log(original, path, data)
    finally:
        path.unlink(missing_ok=True)


def _judge_npz(original, path):
    import heli

    try:
        r = heli.load_result(path)
    except heli.HeliError as e:
        return ("clean", "FileError") if str(path) in str(e) else ("crash", f"error not naming the file: {e}")
    o = _original("npz", original)
    for name in ("t", "x", "x_hat", "x_d", "u", "u_applied", "y_f", "lambda_hat", "zeta_hat"):
        if not same(getattr(r, name), getattr(o, name)):
            return "wrong-silent", f"loaded as a result with different {name}"
    if not same(r.metrics, o.metrics) or not same(r.scenario.to_dict(), o.scenario.to_dict()):
        return "wrong-silent", "loaded as a result with different metrics or scenario"
    return "clean", "loaded equal (the corruption missed the data)"


def _judge_parquet(original, path):
    import pandas as pd

    import heli
    import heli.sweep as hs

    try:
        df = hs.load(path)
    except heli.HeliError as e:
        return ("clean", "FileError") if str(path) in str(e) else ("crash", f"error not naming the file: {e}")
    o = _original("parquet", original)
    try:
        pd.testing.assert_frame_equal(df, o, check_exact=True)
    except AssertionError as e:
        return "wrong-silent", "loaded as a sweep table with different content: " + short(e, 200).replace("\n", " ")
    if not same(df.attrs, o.attrs):
        return "wrong-silent", "loaded as a sweep table with different attrs (description)"
    return "clean", "loaded equal (the corruption missed the data)"


def _judge_log(original, path, data):
    import numpy as np

    import heli
    from heli.realtime import load_log, read_log

    try:
        r = load_log(path)
        header, rows, end, intact = read_log(path)
    except heli.HeliError as e:
        return ("clean", "FileError") if str(path) in str(e) else ("crash", f"error not naming the file: {e}")
    frames = _original("log", original)
    pristine = Path(original).read_bytes()
    o = _first_change(pristine, data)
    head = json.loads(frames[0][3])
    end0 = json.loads(frames[-1][3])
    width = len(head["columns"])
    if not same(header, head):
        return "wrong-silent", "loaded with a different header"
    data_frames = [np.frombuffer(p, dtype="<f8").reshape(-1, width) for k, _, _, p in frames if k == b"D"]
    ends = [e for k, _, e, _ in frames if k == b"D"]
    ptr, taken = 0, []
    for block in data_frames:
        n = len(block)
        taken.append(ptr + n <= len(rows) and np.array_equal(rows[ptr:ptr + n], block))
        ptr += n if taken[-1] else 0
    if ptr != len(rows):
        return "wrong-silent", f"loaded rows that are not whole original frames ({len(rows)} rows)"
    if o is not None:
        needed = [i for i, e in enumerate(ends) if e <= o]
        lost = [i for i in needed if not taken[i]]
        if lost:
            return "data lost", f"frames {lost} before the first damaged byte {o} were dropped"
    if end is not None and not same(end, end0):
        return "wrong-silent", "loaded with a different end record"
    complete = len(rows) == sum(map(len, data_frames)) and end is not None
    if not complete and intact and end is not None:
        return "wrong-silent", "rows missing but the log reads as intact and complete"
    if r.reason != (end["reason"] if end else "incomplete"):
        return "wrong-silent", f"reason {r.reason!r} does not match the end record"
    return "clean", "loaded equal" if complete else "kept the frames before the damage, damage reported"


def task_paths(payload, tmp: Path):
    from heli.cli import main

    what = payload[0]
    root = tmp / "paths"
    shutil.rmtree(root, ignore_errors=True)
    (root / "work").mkdir(parents=True)
    (root / "victim").mkdir()
    cwd = os.getcwd()
    out, err = io.StringIO(), io.StringIO()
    try:
        os.chdir(root / "work")
        if what == "name":
            return _paths_name(payload, root, main, out, err)
        return _paths_refused(payload, root, main, out, err)
    finally:
        os.chdir(cwd)
        shutil.rmtree(root, ignore_errors=True)


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}


def _paths_name(payload, root, main, out, err):
    import tomli_w

    import heli

    _, name, stem = payload
    name = name.replace("{victim}", str(root / "victim"))
    d = heli.preset("case_b_proposed").with_(TINY).to_dict()
    d["name"] = name
    spec = root / "work" / f"{stem}.toml"
    spec.write_text(tomli_w.dumps(d))
    before = _tree(root)
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(["simulate", str(spec), "--out", "results"])
        except SystemExit as e:
            code = e.code
    new = _tree(root) - before
    outside = sorted(p for p in new if not p.startswith("work/results/"))
    if outside:
        return "wrong-silent", f"name {name!r}, file {spec.name!r}: wrote outside --out: {outside}"
    if code == 0:
        npz = [p for p in new if p.endswith(".npz")]
        if len(npz) != 1:
            return "data lost", f"name {name!r}: exit 0 but wrote {sorted(new)}"
        try:
            heli.load_result(root / npz[0])
        except heli.HeliError as e:
            return "data lost", f"name {name!r}: the written result does not load: {e}"
        return "clean", "ran, outputs inside --out"
    if code == 2 and "heli: error:" in err.getvalue():
        return "clean", "refused"
    return "crash", f"exit {code}: {short(err.getvalue())}"


def _paths_refused(payload, root, main, out, err):
    import heli

    _, args, force = payload
    precious = root / "work" / "old.helilog"
    body = b"a log of a run that cannot be repeated\n" * 500
    precious.write_bytes(body)
    argv = ["run", "exp_b_proposed", "--log", str(precious), "--quiet", *args] + (["--force"] if force else [])
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:  # argparse: a usage error naming the option
            code = e.code
        except heli.HeliError as e:
            return "crash", f"{argv}: HeliError escaped main: {e}"
    now = precious.read_bytes() if precious.exists() else None
    if code == 0 and force:
        try:
            r = heli.load_log(precious)
        except heli.HeliError as e:
            return "data lost", f"{argv}: forced run's log does not load: {e}"
        return ("clean", "forced run") if r.reason == "completed" else ("wrong-silent", f"reason {r.reason}")
    if now != body:
        return "wrong-silent", f"{argv}: exit {code} and the existing log was changed"
    if code == 2:
        return "clean", "refused, file kept"
    return "crash", f"{argv}: exit {code}: {short(err.getvalue())}"


def task_quanser(payload, tmp: Path):
    if str(DOUBLE) not in sys.path:
        sys.path.insert(0, str(DOUBLE))
    from quanser.hardware import _device

    import heli
    from heli.errors import HardwareError, HeliError, SafeStopError
    from heli.hardware import LED_WATCHDOG, QuanserAero2
    from heli.realtime import SafetyLimits, load_log, run

    t_fail, n, m, k, watchdog, duration = payload
    s = heli.preset("exp_b_proposed").with_({"fault.Tf": 0.3})
    dev = _device.install(heli.preset("exp_b_proposed"))
    limits = SafetyLimits.for_scenario(s, watchdog_s=watchdog, overrun_budget=None)
    kinds = {kind: c for kind, c in (("analog", n), ("digital", m), ("other", k)) if c}
    armed = []

    def status(st) -> None:
        if st.t >= t_fail and not armed:
            dev.fail_writes.update(kinds)
            armed.append(len(dev.history))

    log = tmp / "q.helilog"
    log.unlink(missing_ok=True)
    error, report = None, None
    try:
        report = run(s, QuanserAero2("0"), duration, 500.0, log, safety=limits, status=status,
                     status_interval=0.002)
    except HeliError as e:
        error = e
    except BaseException:  # noqa: BLE001
        return "crash", f"{payload}: " + traceback.format_exc(limit=6)
    outs = [copy.deepcopy(dev.outputs)]
    time.sleep(0.2)
    outs.append(copy.deepcopy(dev.outputs))
    where = f"fail from t = {t_fail:.3f} s: analog {n}, digital {m}, LED {k}, watchdog {watchdog} s"
    for when, o in zip(("at once", "0.2 s later"), outs):
        if o["analog"] != {0: 0.0, 1: 0.0} or o["digital"] != {0: 0, 1: 0}:
            return "wrong-silent", f"{where}: motors live {when} after the stop: {o}"
    kinds_seen = [h[0] for h in dev.history]
    failed = {kd: kinds_seen.count(kd + "_failed") for kd in ("analog", "digital", "other")}
    expired = "watchdog_expired" in kinds_seen
    stop = (error.stop.to_dict() if isinstance(error, SafeStopError) and error.stop is not None else
            report.stop if report is not None else None)
    try:
        end = load_log(log).end
    except HeliError as e:
        return "data lost", f"{where}: the log does not load: {e}"
    if end is None:
        return "data lost", f"{where}: the log has no end record"
    if stop is None:
        stop = end["stop"]
    if not same(end["stop"], stop):
        return "data lost", f"{where}: the log's stop record {end['stop']} differs from the error's {stop}"
    stop_failed = not (stop["zero_volts"] and stop["disabled"])
    if isinstance(error, SafeStopError) != bool(stop["errors"]):
        return "wrong-silent", f"{where}: {type(error).__name__ if error else 'no error'} with stop {stop}"
    if (failed["analog"] or failed["digital"] > 2 or failed["other"] or expired) and error is None:
        return "wrong-silent", f"{where}: writes failed ({failed}, expired {expired}) but run returned normally"
    # the stop record against the card's history
    writes = [h for h in dev.history if h[0] in ("analog", "digital")]
    last = {kd: next((v for kk, v in reversed(writes) if kk == kd), None) for kd in ("analog", "digital")}
    if stop["zero_volts"] and last["analog"] != {0: 0.0, 1: 0.0}:
        return "wrong-silent", f"{where}: stop says 0 V confirmed, last analog write {last['analog']}"
    if stop["disabled"] and last["digital"] != {0: 0, 1: 0}:
        return "wrong-silent", f"{where}: stop says disabled, last digital write {last['digital']}"
    if stop_failed:
        if stop["watchdog"] != "expired" or "watchdog_stop" in kinds_seen or not expired:
            return "wrong-silent", f"{where}: failed stop not left to the watchdog: {stop}"
        if tuple(outs[0]["other"].values()) != LED_WATCHDOG:
            return "wrong-silent", f"{where}: failed stop, outputs not in the expiry state: {outs[0]}"
    # retries: 3 tries each, when the run's error was the loop's failed analog write
    loop_write_failed = isinstance(getattr(error, "run_error", error), HardwareError) and \
        "write_analog" in str(getattr(error, "run_error", error)) and not expired
    if loop_write_failed and armed:
        want_zero = (n - 1) < 3
        want_disabled = m < 3
        if (stop["zero_volts"], stop["disabled"]) != (want_zero, want_disabled):
            return "wrong-silent", (f"{where}: after {n} analog / {m} digital failures the stop gave "
                                    f"0 V {stop['zero_volts']}, disabled {stop['disabled']}; 3 tries "
                                    f"each should give {want_zero}, {want_disabled}")
    if error is None:
        return "clean", f"completed ({report.reason})"
    return "clean", type(error).__name__ + (" (watchdog cut the outputs)" if stop_failed else "")


TASKS = {"fuzz": task_fuzz, "toml": task_toml, "file": task_file, "paths": task_paths,
         "quanser": task_quanser}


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
            out = TASKS[kind](payload, tmp_path)
        except BaseException as e:  # noqa: BLE001 - every exception is an outcome
            out = ("crash", f"{type(e).__module__}.{type(e).__name__}: "
                   + traceback.format_exc(limit=8))
        conn.send(out)


# ============================================================================================
# Main side: the pool (a crash or a hang costs one worker, never the script)
# ============================================================================================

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


# ============================================================================================
# Generators (main side, seeded)
# ============================================================================================

_WORDS = ("truth", "zero", "innovation", "estimate", "grid", "diagonal", "explicit", "sampled",
          "continuous", "printed", "corrected", "lyapunov", "consistent", "observer", "regressor",
          "paper", "nominal", "command", "filter", "analytic", "proposed", "comparison", "", "../x",
          "/etc/passwd", "..", "nul\0", "x" * 200, "1e3", "nan", "true")
_SPECIAL = (0, 1, -1, 0.0, -0.0, 1e-12, -1e-12, 1e12, 1e308, -1e308, 5e-324, 10**400, -10**400,
            10**30, 2**63, 2**64 + 1, 55, 256, 4, 50, 51, float("nan"), float("inf"), float("-inf"))




def _number(rng: random.Random):
    c = rng.random()
    if c < 0.4:
        return rng.choice(_SPECIAL)
    if c < 0.6:
        return rng.uniform(-10, 10)
    if c < 0.8:
        return rng.randint(-10**6, 10**6)
    return rng.uniform(-1, 1) * 10 ** rng.randint(-30, 30)


def _text(rng: random.Random, n: int) -> str:
    pool = "abcxyz019_.-/\\ \t\"'=[]{}#,\n\0é€\U0001f600\udc80"
    return "".join(rng.choice(pool) for _ in range(rng.randint(0, n)))


def _value(rng: random.Random):
    c = rng.random()
    if c < 0.35:
        return _number(rng)
    if c < 0.42:
        return rng.random() < 0.5
    if c < 0.55:
        return rng.choice(_WORDS)
    if c < 0.62:
        return _text(rng, 8)
    if c < 0.82:
        return [_number(rng) for _ in range(rng.choice([0, 1, 2, 3, 4, 5, 8, 9, 256]))]
    if c < 0.9:
        return [[_number(rng) for _ in range(rng.randint(0, 4))] for _ in range(rng.randint(0, 4))]
    if c < 0.95:
        return {rng.choice(["a", "enabled", "pitch", "layout"]): _number(rng) for _ in range(rng.randint(0, 2))}
    return None






def gen_fuzz(rng: random.Random, n: int) -> list:
    import heli

    dicts = {p: heli.preset(p).with_(SHORT).to_dict() for p in PRESETS}
    keys = sorted(set(leaves(dicts[PRESETS[0]])) - {"simulation.max_steps"})
    extra = ["observer.r3", "x.y", "observer", "simulation.envelope", "fault.lam[0]", "rbf", "",
             "plant.m.x", "Simulation.t_end"]
    out = []
    for _ in range(n):
        preset = rng.choice(PRESETS)
        chosen = rng.sample(keys, rng.randint(1, 3))
        if rng.random() < 0.05:
            chosen.append(rng.choice(extra))
        overrides = {}
        for key in chosen:
            if key in keys and rng.random() < 0.5:
                overrides[key] = near(get(dicts[preset], key), rng.choice([0.0, 0.1, 0.5, 2.0, 10.0, -1.0]))
            else:
                overrides[key] = _value(rng)
        out.append((preset, overrides))
    return out


def gen_toml(rng: random.Random, n: int, saved: str) -> list[bytes]:
    import tomli_w

    sections = ["simulation", "fault", "observer", "rbf", "controller", "plant", "sensor", "x", "name"]
    names = ["t_end", "Tf", "P11", "nodes", "kind", "dt", "lam", "max_steps", "typo", "layout",
             "centres", "seed", "x0", "name", "enabled", "limit"]
    lines = ["[simulation]", "t_end = ", "= 3", "[[rbf]]", "dt = 1e-4", "x = [1,", 'name = "../../etc"',
             "\x00", "Tf = inf", "[fault]", "lam = [0.5]", "[rbf.observer]", 'layout = "explicit"',
             "centres = [[1,2,3,4]]", "t_end = 1e400", "max_steps = -1", "[simulation.envelope]",
             'mode = "sampled"', "sample_rate = 3e-7", "nodes = 256", "P11 = nan"]
    saved_lines = saved.splitlines()
    out = []
    for _ in range(n):
        c = rng.random()
        if c < 0.3:
            table = {}
            for _ in range(rng.randint(0, 3)):
                sec = rng.choice(sections)
                v = {rng.choice(names): _toml_value(rng) for _ in range(rng.randint(0, 3))}
                table[sec] = v if sec != "name" or rng.random() < 0.5 else rng.choice(_WORDS)
            try:
                text = tomli_w.dumps(table)
            except Exception:  # noqa: BLE001 - something tomli_w cannot write: plain text then
                text = repr(table)
            out.append(text.encode("utf-8", "surrogatepass"))
        elif c < 0.45:
            out.append(_text(rng, 80).encode("utf-8", "surrogatepass"))
        elif c < 0.6:
            out.append("\n".join(rng.choice(lines) for _ in range(rng.randint(0, 7))).encode())
        elif c < 0.65:
            out.append(bytes(rng.randrange(256) for _ in range(rng.randint(0, 64))))
        else:  # a real scenario, mutated
            ls = list(saved_lines)
            for _ in range(rng.randint(1, 4)):
                op = rng.random()
                i = rng.randrange(len(ls)) if ls else 0
                if not ls:
                    break
                if op < 0.25:
                    del ls[i]
                elif op < 0.4:
                    ls.insert(i, ls[rng.randrange(len(ls))])
                elif op < 0.8 and " = " in ls[i]:
                    key = ls[i].split(" = ")[0]
                    ls[i] = key + " = " + rng.choice(_TOKENS)
                else:
                    ls = ls[:i]
            out.append("\n".join(ls).encode())
    return out


_TOKENS = ("nan", "inf", "-1", "0", "1e400", '"x"', "[]", "[1, 2, 3]", "true", "1e-300", "-0.0", "{}",
           "10", '"../x"', "-inf", "1_000", "0x10", "2e308")


def _toml_value(rng: random.Random):
    c = rng.random()
    if c < 0.5:
        return _number(rng)  # ints beyond 64 bits too: tomli_w writes them, tomllib reads them
    if c < 0.7:
        return rng.choice(_WORDS).replace("\0", "")
    if c < 0.8:
        return rng.random() < 0.5
    return [rng.uniform(-5, 5) for _ in range(rng.randint(0, 5))]


def corrupt(rng: random.Random, data: bytes) -> tuple[str, bytes]:
    kind = rng.choice(["truncate", "flip", "zero", "append"] if rng.random() < 0.1 else
                      ["truncate", "flip", "zero"])
    b = bytearray(data)
    if kind == "truncate":
        cut = rng.randrange(len(data))
        return f"truncated at {cut} of {len(data)}", bytes(b[:cut])
    if kind == "flip":
        where = sorted(rng.randrange(len(b)) for _ in range(rng.choice([1, 1, 2, 8])))
        for i in where:
            b[i] ^= rng.randrange(1, 256)
        return f"bytes flipped at {where}", bytes(b)
    if kind == "zero":
        length = rng.choice([1, 4, 16, 256, 4096])
        start = rng.randrange(len(b))
        b[start:start + length] = bytes(len(b[start:start + length]))
        return f"zeroed [{start}, {start + length})", bytes(b)
    tail = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    return f"{len(tail)} bytes appended", bytes(b) + tail


def gen_paths(rng: random.Random, n: int) -> list:
    nasty = ["../victim/data", "{victim}/data", "a/b", "..", ".", ".hidden", "-rf", "two words",
             "x" * 129, "back\\slash", "nul\0", "tab\t", "", "ok_name", "../../../../etc/cron.d/x",
             "victim/../../victim/x", "é", "a" * 128, "CON", "~/x"]
    stems = ["s", "-rf", "..a", "a b", "s.npz", "x" * 60, "é"]
    bad_opts = [["--duration", "-1"], ["--duration", "nan"], ["--duration", "inf"], ["--duration", "1e9"],
                ["--duration", "abc"], ["--rate", "0"], ["--rate", "-5"], ["--rate", "1e9"],
                ["--rate", "nan"], ["--voltage-limit", "30"], ["--voltage-limit", "-1"],
                ["--voltage-limit", "nan"], ["--watchdog", "0"], ["--watchdog", "-1"], ["--watchdog", "nan"],
                ["--input-delay", "-1"], ["--rt-priority", "0"], ["--tf", "nan"], ["--tf", "-1"]]
    out = []
    for i in range(n):
        if i % 2 == 0:
            name = rng.choice(nasty) if rng.random() < 0.7 else _text(rng, 12).replace("\udc80", "")
            out.append(("name", name, rng.choice(stems) if name == "" or rng.random() < 0.2 else "s"))
        else:
            opts = list(rng.choice(bad_opts))
            if rng.random() < 0.3:
                opts += rng.choice(bad_opts)
            out.append(("refused", opts + ["--duration", "0.05", "--watchdog", "5", "--no-overrun-budget"]
                        if rng.random() < 0.15 else opts, rng.random() < 0.6))
    return out


def gen_quanser(rng: random.Random, n: int) -> list:
    counts = [0, 1, 2, 3, 4, 5, math.inf]
    out = []
    for _ in range(n):
        a, d = rng.choice(counts), rng.choice(counts)
        if a == d == 0:
            a = rng.choice(counts[1:])
        k = rng.choice([0, 0, 0, 1, math.inf])
        out.append((round(rng.uniform(0.02, 0.45), 3), a, d, k, rng.choice([0.05, 0.1, 0.2]), 0.6))
    return out


# ============================================================================================
# Subprocess probes (main side)
# ============================================================================================

def heli_cmd() -> list[str]:
    exe = Path(sys.executable).parent / "heli"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "heli.cli"]


def _spawn(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(heli_cmd() + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def _finish(p: subprocess.Popen, timeout: float) -> tuple[int | None, str, str]:
    try:
        out, err = p.communicate(timeout=timeout)
        return p.returncode, out, err
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        return None, out, err


def make_log(tmp: Path) -> tuple[Path, float]:
    """A real log, and the start-up time of heli run (spawn to the log's header)."""
    log = tmp / "orig.helilog"
    t0 = time.time()
    p = _spawn(["run", "exp_b_proposed", "--backend", "virtual", "--duration", "1", "--log", str(log),
                "--quiet", "--watchdog", "1", "--no-overrun-budget"], tmp)
    while not log.exists() and p.poll() is None:
        time.sleep(0.002)
    startup = time.time() - t0
    code, _, err = _finish(p, 60)
    if code != 0:
        raise SystemExit(f"probe setup: heli run failed ({code}): {err}")
    return log, startup


def probe_signal(rng: random.Random, sig: signal.Signals, n: int, tmp: Path, startup: float):
    from heli.realtime import load_log

    results = []
    for i in range(n):
        log = tmp / f"sig-{sig.name}-{i}.helilog"
        delay = rng.uniform(0.3 * startup, startup + RUN_DURATION * 1.05)
        second = sig != signal.SIGKILL and rng.random() < 1 / 3
        gap = rng.uniform(0.0, 0.05)
        desc = f"{sig.name} at {delay:.3f} s after spawn" + (f", again {gap * 1e3:.0f} ms later" if second else "")
        p = _spawn(["run", "exp_b_proposed", "--backend", "virtual", "--duration", str(RUN_DURATION),
                    "--log", str(log), "--quiet", "--watchdog", "1", "--no-overrun-budget"], tmp)
        spawned = time.time()
        while time.time() < spawned + delay and p.poll() is None:
            time.sleep(0.001)
        t_kill = time.time()
        if p.poll() is None:
            p.send_signal(sig)
            if second:
                time.sleep(gap)
                if p.poll() is None:
                    p.send_signal(sig)
        code, out, err = _finish(p, 20 + RUN_DURATION)
        if code is None:
            results.append(("hang", f"{desc}: no exit within {20 + RUN_DURATION:g} s"))
            continue
        results.append(_judge_signal(sig, desc, code, err, log, t_kill, load_log))
    return results


def _judge_signal(sig, desc, code, err, log, t_kill, load_log):
    import heli

    if not log.exists():
        if sig == signal.SIGKILL or code in (-sig, 128 + sig, 1):
            return "clean", "stopped before the run began"
        return "crash", f"{desc}: no log, exit {code}: {short(err)}"
    try:
        r = load_log(log)
    except heli.HeliError as e:
        return "data lost", f"{desc}: the log does not load: {e}"
    rows = len(r.t)
    if sig == signal.SIGKILL:
        if r.end is not None:
            return "clean", "completed before the kill"
        rate, flush = r.meta["rate_hz"], r.meta.get("flush_interval", 0.1)
        t_last = (r.t[-1] + 1 / rate) if rows else 0.0
        lost = (t_kill - r.meta["started_unix"]) - t_last
        if lost > flush + KILL_SLACK:
            return "data lost", (f"{desc}: {rows} rows, last t = {t_last:.3f} s, killed at "
                                 f"{t_kill - r.meta['started_unix']:.3f} s: lost {lost:.3f} s > "
                                 f"{flush} s flush interval (+{KILL_SLACK} s slack)")
        return "clean", f"lost {lost * 1e3:.0f} ms"
    if r.end is None:
        return "crash", f"{desc}: exit {code}, the log has no end record (no safe stop recorded): {short(err)}"
    stop = r.end.get("stop") or {}
    if not (stop.get("zero_volts") and stop.get("disabled")):
        return "wrong-silent", f"{desc}: stop record {stop}: machine not safe"
    if rows != r.end.get("periods"):
        return "data lost", f"{desc}: {rows} rows in the log, {r.end.get('periods')} periods ran"
    want = {"interrupted": 130, "terminated": 143, "completed": 0, "error": 2}.get(r.reason)
    # A signal that arrives once the safe stop is done and the log closed (a
    # late one, or the second of two) meets Python's default handler during
    # the summary: the process dies of it, which a shell reports as 128 + N,
    # the documented status. The machine was already safe and the log whole.
    after_stop = code == -sig and r.reason in ("completed", {signal.SIGINT: "interrupted",
                                                             signal.SIGTERM: "terminated"}[sig])
    if code != want and not after_stop:
        kind = "crash" if "Traceback" in err else "wrong-silent"
        return kind, f"{desc}: reason {r.reason!r} but exit {code}: {short(err)}"
    return "clean", r.reason + (" (then killed by the signal after the stop)" if after_stop else "")


def sweep_reference(tmp: Path) -> tuple[Path, float]:
    """The uninterrupted sweep (its table, and its wall time)."""
    spec = tmp / "spec.toml"
    spec.write_text(SWEEP_SPEC)
    ref = tmp / "whole.parquet"
    parts = ref.with_name(ref.name + ".parts")
    t0 = time.time()
    p = _spawn(["sweep", str(spec), "--out", str(ref), "--workers", "1"], tmp)
    first = None
    while p.poll() is None:
        if first is None and parts.is_dir() and any(f.name.startswith("part-") for f in parts.iterdir()):
            first = time.time() - t0
        time.sleep(0.003)
    code, out, err = _finish(p, 120)
    if code != 0:
        raise SystemExit(f"probe setup: heli sweep failed ({code}): {err}")
    total = time.time() - t0
    return ref, (first if first is not None else 0.5 * total, total)


def probe_sweep(rng: random.Random, n: int, tmp: Path, ref: Path, t_ref: tuple[float, float]):
    import pandas as pd

    import heli.sweep as hs

    spec = tmp / "spec.toml"
    whole = hs.load(ref)
    results = []
    for i in range(n):
        outp = tmp / f"kill{i}" / "r.parquet"
        parts = outp.with_name("r.parquet.parts")
        # from a little before the first chunk is saved to the end
        delay = rng.uniform(0.7 * t_ref[0], t_ref[1])
        desc = f"SIGKILL at {delay:.2f} s of a {t_ref[1]:.2f} s sweep (first chunk at {t_ref[0]:.2f} s)"
        p = _spawn(["sweep", str(spec), "--out", str(outp), "--workers", "1"], tmp)
        seen: set[str] = set()
        start = time.time()
        while time.time() < start + delay and p.poll() is None:
            if parts.is_dir():
                with contextlib.suppress(OSError):
                    seen.update(f.name for f in parts.iterdir() if f.name.startswith("part-"))
            time.sleep(0.003)
        if p.poll() is None:
            p.kill()
        p.communicate()
        if parts.is_dir():
            seen.update(f.name for f in parts.iterdir() if f.name.startswith("part-"))
        gone = sorted(s for s in seen if not (parts / s).exists())
        if gone and not outp.exists():
            results.append(("data lost", f"{desc}: parts {gone} gone after the kill"))
            continue
        saved = 0
        if parts.is_dir() and seen:
            try:
                saved = len(pd.read_parquet(parts))
            except Exception as e:  # noqa: BLE001
                results.append(("data lost", f"{desc}: the checkpoint does not read: {type(e).__name__}: {e}"))
                continue
        code, out, err = _finish(_spawn(["sweep", str(spec), "--out", str(outp), "--workers", "1", "--resume"],
                                        tmp), 120)
        if code is None:
            results.append(("hang", f"{desc}: --resume did not finish in 120 s"))
            continue
        if code != 0:
            kind = "crash" if "Traceback" in err else "data lost"
            results.append((kind, f"{desc} ({saved} runs saved): --resume exit {code}: {short(err)}"))
            continue
        try:
            resumed = hs.load(outp)
            pd.testing.assert_frame_equal(resumed, whole, check_exact=True)
            assert same(resumed.attrs, whole.attrs), "attrs differ"
        except Exception as e:  # noqa: BLE001
            results.append(("wrong-silent", f"{desc}: resumed table differs: {short(e)}"))
            continue
        results.append(("clean", f"{saved} runs kept, resumed equal"))
    return results


# ============================================================================================
# The run
# ============================================================================================

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="about a tenth of the tries")
    ap.add_argument("--out", default="probe.md", help="Markdown report (default probe.md)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    tries = QUICK if args.quick else TRIES
    t_start = time.time()
    import warnings

    warnings.simplefilter("ignore")
    import heli

    rngs = {name: random.Random(f"{args.seed}:{name}") for name in TRIES}
    tmp = Path(tempfile.mkdtemp(prefix="heli-probe-"))
    table: dict[str, list[tuple[str, str]]] = {}
    times: dict[str, float] = {}

    def annotated(results, payloads):
        return [(c, note if c == "clean" else f"input {short(repr(p), 400)}: {note}")
                for (c, note), p in zip(results, payloads)]

    def record(name: str, results, t0: float) -> None:
        table[name] = results
        times[name] = time.time() - t0
        c = Counter(cat for cat, _ in results)
        print(f"  {name}: {len(results)} tries, " + ", ".join(f"{c[k]} {k}" for k in CATEGORIES if c[k])
              + f" ({times[name]:.0f} s)", file=sys.stderr, flush=True)

    try:
        # setup: the original files
        print("probe: setup (sweep reference, a log, a result)", file=sys.stderr, flush=True)
        t0 = time.time()
        (tmp / "sweep").mkdir()
        parquet, t_ref = sweep_reference(tmp / "sweep")
        log, startup = make_log(tmp)
        npz = tmp / "orig.npz"
        heli.simulate(heli.preset("case_b_proposed").with_({"simulation.t_end": 0.3, "fault.Tf": 0.1})).save(npz)
        times["setup"] = time.time() - t0

        pool = Pool(tmp)
        try:
            t0 = time.time()
            ps = gen_fuzz(rngs["config fuzz"], tries["config fuzz"])
            record("config fuzz", annotated(pool.run("fuzz", ps, BUDGET["fuzz"]), ps), t0)
            t0 = time.time()
            saved = tmp / "saved.toml"
            heli.preset("case_b_proposed").save(saved)
            ps = gen_toml(rngs["random TOML"], tries["random TOML"], saved.read_text())
            record("random TOML", annotated(pool.run("toml", ps, BUDGET["toml"]), ps), t0)
            for name, path, kind in (("corrupted result (.npz)", npz, "npz"),
                                     ("corrupted log (.helilog)", log, "log"),
                                     ("corrupted sweep (.parquet)", parquet, "parquet")):
                t0 = time.time()
                data, rng = path.read_bytes(), rngs[name]
                payloads = [(kind, str(path), *corrupt(rng, data)) for _ in range(tries[name])]
                res = pool.run("file", payloads, BUDGET["file"])
                res = [(c, f"{p[2]}: {note}" if c != "clean" else note) for (c, note), p in zip(res, payloads)]
                record(name, res, t0)
            t0 = time.time()
            ps = gen_paths(rngs["output paths"], tries["output paths"])
            record("output paths", annotated(pool.run("paths", ps, BUDGET["paths"]), ps), t0)
            t0 = time.time()
            qs = gen_quanser(rngs["Quanser double, failing writes"], tries["Quanser double, failing writes"])
            record("Quanser double, failing writes", annotated(pool.run("quanser", qs, BUDGET["quanser"]), qs), t0)
        finally:
            pool.close()

        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            name = f"heli run {sig.name}"
            t0 = time.time()
            (tmp / "sig").mkdir(exist_ok=True)
            record(name, probe_signal(rngs[name], sig, tries[name], tmp / "sig", startup), t0)
        name = "heli sweep SIGKILL + --resume"
        t0 = time.time()
        record(name, probe_sweep(rngs[name], tries[name], tmp / "sweep", parquet, t_ref), t0)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    total = time.time() - t_start
    report = render(table, times, total, args)
    print(report)
    Path(args.out).write_text(report)
    return 0


def render(table, times, total, args) -> str:
    import heli

    order = list(TRIES)
    lines = ["| probe | tries | clean errors | wrong-silent | crashes | hangs | data lost |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    sums = Counter()
    for name in order:
        res = table.get(name, [])
        c = Counter(cat for cat, _ in res)
        sums.update(c)
        sums["tries"] += len(res)
        lines.append(f"| {name} | {len(res)} | " + " | ".join(str(c[k]) for k in CATEGORIES) + " |")
    lines.append(f"| **all** | **{sums['tries']}** | " + " | ".join(f"**{sums[k]}**" for k in CATEGORIES) + " |")
    head = [f"# heli probes ({'quick' if args.quick else 'full'}, seed {args.seed})", "",
            f"`python tools/probe.py{' --quick' if args.quick else ''} --seed {args.seed}`; heli "
            f"{heli.__version__}, Python {platform.python_version()}, {platform.machine()}, "
            f"{os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M')}; {total:.0f} s "
            f"(setup {times.get('setup', 0):.0f} s).", ""]
    notes = ["", "## Clean outcomes, by kind", ""]
    for name in order:
        c = Counter(note.split(":")[0][:60] for cat, note in table.get(name, []) if cat == "clean")
        if c:
            notes.append(f"- {name} ({times.get(name, 0):.0f} s): "
                         + ", ".join(f"{k} {v}" for k, v in c.most_common(8)))
    found = ["", "## Everything not clean", ""]
    any_found = False
    for name in order:
        bad = [(cat, note) for cat, note in table.get(name, []) if cat != "clean"]
        if not bad:
            continue
        any_found = True
        found.append(f"### {name}: {len(bad)}")
        found.append("")
        for cat, note in bad[:12]:
            found.append(f"- **{cat}**: " + note.strip().replace("\n", "\n  "))
        if len(bad) > 12:
            found.append(f"- ... and {len(bad) - 12} more")
        found.append("")
    if not any_found:
        found.append("Nothing: every try was clean.")
    return "\n".join(head + lines + notes + found) + "\n"


if __name__ == "__main__":
    sys.exit(main())
