"""Family "crafted result / log / sweep files": valid structure, hostile
content. A saved result whose metrics or trajectories are replaced (NaN,
infinities, strings, wrong widths, a status its metrics contradict, metrics
missing or extra); a log whose rows hold non-finite values or whose column
names are not names (commas, line breaks, a leading underscore, non-ASCII);
a sweep table with a valid digest and bogus statuses, infinite metrics,
divergences on ok rows, dropped columns, or one heli did not write (no
digest, an extension type). Clean: a HeliError naming the file, or a load
that passes the probe's own check of what the writer promises (below), the
exports of a log included; a load that fails it is wrong-silent."""

from __future__ import annotations

import io
import json
import math
import random
import zipfile
from pathlib import Path

from .common import LOG_FRAME, call_with, error_names, log_frame

HOSTILE = [math.nan, math.inf, -math.inf, "nan", "0", True, False, None, [], [1.0], [[1.0]], {}, 10**400,
           [math.nan, math.nan], [math.inf, 0.0], "yes", 1e308]
NAMES = ["a,b", "a\nb", "_x", "é", "", "x y", '"q"', "1x", "x" * 64, "ok_name", "Δt", "a;b", "tab\t"]


def gen_hostile(rng: random.Random, n: int) -> list:
    return [(rng.choice(["result", "result", "log", "sweep"]), rng.randrange(2**32)) for _ in range(n)]


# -- results -------------------------------------------------------------------------------------

def _result_sane(r) -> str | None:
    """What breaks the writer's promise in a loaded result, or None (the
    probe's own reading of docs/scenario.md: metrics of the core's table,
    an ok run finite, a diverged one saying when and why)."""
    import numpy as np

    from heli.run.units import METRIC_TABLE

    kinds = {e["name"]: (e["kind"], len(e["components"])) for e in METRIC_TABLE}
    if set(r.metrics) != set(kinds):
        return f"metrics {sorted(set(r.metrics) ^ set(kinds))} differ from the core's table"
    if not isinstance(r.metrics["diverged"], bool):
        return f"diverged = {r.metrics['diverged']!r}"
    for name, (kind, width) in kinds.items():
        v = r.metrics[name]
        if kind in ("number", "outcome"):
            vals = v if width and kind == "number" else [v]
            if width and kind == "number" and v is not None and (not isinstance(v, list) or len(v) != width):
                return f"{name} = {v!r}"
            if not all(x is None or (type(x) in (int, float) and math.isfinite(x)) for x in (vals or [])):
                return f"{name} = {v!r}"
    if r.metrics["diverged"] and not (r.metrics["diverged_reason"] and r.metrics["t_diverged"] is not None):
        return "diverged without when and why"
    if not r.metrics["diverged"] and r.metrics["t_diverged"] is not None:
        return "ok with a divergence time"
    for name, a in r.arrays().items():
        if np.asarray(a).size and not np.isfinite(a).all():
            return f"{name} not finite"
    return None


def _result(rng: random.Random, original: str, path: Path) -> str:
    import numpy as np

    with zipfile.ZipFile(original) as z:
        members = {name: z.read(name) for name in z.namelist()}
    meta = json.loads(str(np.load(io.BytesIO(members["meta.npy"]))))
    done = []
    for _ in range(rng.randint(1, 3)):
        c = rng.random()
        names = sorted(meta["metrics"])
        if c < 0.55 and names:
            name = rng.choice(names)
            meta["metrics"][name] = rng.choice(HOSTILE)
            done.append(f"metric {name} = {meta['metrics'][name]!r}"[:80])
        elif c < 0.65 and names:
            done.append(f"metric {meta['metrics'].pop(rng.choice(names))!r} dropped")
        elif c < 0.7:
            meta["metrics"][rng.choice(["speed", "x", "tracking_rms"])] = 1.0
            done.append("an unknown metric")
        elif c < 0.75:
            meta["metrics"] = {}
            done.append("empty metrics")
        else:
            signal = rng.choice(["t", "x", "x_hat", "x_d", "u", "u_applied", "y_f", "lambda_hat", "zeta_hat"])
            a = np.load(io.BytesIO(members[f"{signal}.npy"])).copy()
            if a.size:
                a.reshape(-1)[rng.randrange(a.size) if rng.random() < 0.7 else slice(None)] = \
                    rng.choice([math.nan, math.inf, -math.inf])
            f = io.BytesIO()
            np.save(f, a)
            members[f"{signal}.npy"] = f.getvalue()
            done.append(f"{signal} not finite")
    f = io.BytesIO()
    np.save(f, np.array(json.dumps(meta)))
    members["meta.npy"] = f.getvalue()
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return "; ".join(done)


# -- logs ------------------------------------------------------------------------------------------

def _log(rng: random.Random, original: str, path: Path) -> str:
    import numpy as np

    data = Path(original).read_bytes()
    frames, pos = [], 8
    size = LOG_FRAME.size
    while pos + size <= len(data):
        kind, length, _ = LOG_FRAME.unpack_from(data, pos)
        frames.append([kind, data[pos + size:pos + size + length]])
        pos += size + length
    header = json.loads(frames[0][1])
    width, done = len(header["columns"]), []
    if rng.random() < 0.4:
        k = rng.randrange(width)
        header["columns"][k] = rng.choice(NAMES)
        frames[0][1] = json.dumps(header).encode()
        done.append(f"column {k} named {header['columns'][k]!r}")
    data_frames = [f for f in frames if f[0] == b"D"]
    for f in rng.sample(data_frames, min(len(data_frames), rng.randint(0 if done else 1, 3))):
        rows = np.frombuffer(f[1], "<f8").reshape(-1, width).copy()
        if rng.random() < 0.2:
            rows[:] = math.nan
            done.append("a frame of NaN rows")
        else:
            col = rng.randrange(width)
            rows[rng.randrange(len(rows)), col] = rng.choice([math.nan, math.inf, -math.inf])
            done.append(f"a non-finite {header['columns'][col]}")
        f[1] = rows.astype("<f8").tobytes()
    path.write_bytes(data[:8] + b"".join(log_frame(k, p) for k, p in frames))
    return "; ".join(done)


def _log_sane(path: Path, tmp: Path) -> str | None:
    """What breaks the promise in a loaded log and its exports, or None."""
    import re

    import numpy as np
    import scipy.io

    import heli
    from heli.realtime.export import export_log

    r = heli.load_log(path)
    names = r.meta["columns"]
    if not all(re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,62}", c) for c in names):
        return f"loaded with the column names {names!r}"
    for c, a in r.signals.items():
        a = np.asarray(a)
        bad = ~np.isfinite(a) & ~(np.isnan(a) if c.startswith("rotor_speed") else False)
        if bad.any():
            return f"loaded with non-finite {c}"
    for k, v in r.metrics.items():
        if isinstance(v, float) and not math.isfinite(v):
            return f"metric {k} = {v}"
    csv = call_with(export_log, path, "csv", tmp / "e.csv", force=True)
    if csv.read_text().splitlines()[0].split(",") != names:
        return "the CSV header is not the column names"
    mat = scipy.io.loadmat(call_with(export_log, path, "mat", tmp / "e.mat", force=True))
    if not set(names) <= set(mat):
        return f"the MAT file lacks columns {sorted(set(names) - set(mat))}"
    return None


# -- sweep tables ----------------------------------------------------------------------------------

def _sweep(rng: random.Random, original: str, path: Path) -> str:
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    from heli.sweep.storage import _save_parquet

    frame = pd.read_parquet(original)
    frame.attrs = json.loads(pq.read_schema(original).metadata[b"PANDAS_ATTRS"])
    c = rng.random()
    metrics = [m for m in frame.columns if frame[m].dtype == float]
    if c < 0.2:
        frame.loc[rng.randrange(len(frame)), "status"] = rng.choice(["fine", "", "OK", "invalid ", "nan"])
        what = "a bogus status"
    elif c < 0.4:
        frame.loc[rng.randrange(len(frame)), rng.choice(metrics)] = rng.choice([math.inf, -math.inf])
        what = "an infinite metric"
    elif c < 0.55:
        ok = frame.index[frame["status"] == "ok"]
        frame.loc[ok[0], rng.choice(["t_diverged", "diverged_value", "diverged_bound"])] = 0.5
        what = "a divergence on an ok row"
    elif c < 0.65:
        del frame[rng.choice(metrics)]
        what = "a metric column dropped"
    elif c < 0.75:
        frame["run"] = frame["run"].to_numpy()[::-1].copy()
        what = "runs out of order"
    elif c < 0.85:
        frame.to_parquet(path)
        return "a Parquet heli did not write"
    else:
        t = pa.Table.from_pandas(frame, preserve_index=False)
        meta = {b"ARROW:extension:name": b"arrow.py_extension_type", b"ARROW:extension:metadata": b"\x80\x04N."}
        col = rng.choice(t.column_names)
        fields = [f.with_metadata(meta) if f.name == col else f for f in t.schema]
        pq.write_table(t.cast(pa.schema(fields, metadata=t.schema.metadata)), path)
        return f"an extension type on {col}"
    _save_parquet(frame, path)  # a valid digest, as a crafted file has
    return what


def _sweep_sane(frame) -> str | None:
    import numpy as np

    if not set(frame["status"]) <= {"ok", "diverged", "invalid"}:
        return f"statuses {sorted(set(frame['status']))}"
    ran = (frame["status"] != "invalid").to_numpy()  # a refused run keeps the value it was refused for
    for c in frame.columns:
        if frame[c].dtype == float and np.isinf(frame[c].to_numpy()[ran]).any():
            return f"infinite {c}"
    ok = frame["status"] != "diverged"
    for c in ("t_diverged", "diverged_value", "diverged_bound"):
        if c not in frame or frame.loc[ok, c].notna().any():
            return f"{c} on rows that did not diverge (or missing)"
    if not (np.diff(frame["run"].to_numpy()) > 0).all():
        return "runs out of order"
    return None


def task_hostile(payload, tmp: Path):
    import heli
    import heli.sweep as hs

    kind, seed, originals = payload
    rng = random.Random(seed)
    path = tmp / {"result": "h.npz", "log": "h.helilog", "sweep": "h.parquet"}[kind]
    what = {"result": _result, "log": _log, "sweep": _sweep}[kind](rng, originals[kind], path)
    try:
        if kind == "result":
            problem = _result_sane(heli.load_result(path))
        elif kind == "log":
            problem = _log_sane(path, tmp)
        else:
            problem = _sweep_sane(hs.load(path))
    except heli.HeliError as e:
        if error_names(e, path):
            return "clean", type(e).__name__
        return "crash", f"{kind} with {what}: {type(e).__name__} not naming the file: {str(e)[:200]}"
    if problem:
        return "wrong-silent", f"{kind} with {what}: {problem}"
    return "clean", "loaded: the change left it valid"
