"""Families "corrupted result / log / sweep": a saved result, a real log and
a sweep table, truncated, flipped, zeroed or appended to, then loaded."""

from __future__ import annotations

import json
import random
from pathlib import Path

from .common import same, short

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


def _load(load, path):
    """(what ``load(path)`` gives, None), or (None, the outcome of its refusal)."""
    import heli

    try:
        return load(path), None
    except heli.HeliError as e:
        return None, ("clean", "FileError") if str(path) in str(e) else ("crash", f"error not naming the file: {e}")


def _judge_npz(original, path):
    import heli

    r, refused = _load(heli.load_result, path)
    if refused:
        return refused
    o = _original("npz", original)
    for name in ("t", "x", "x_hat", "x_d", "u", "u_applied", "y_f", "lambda_hat", "zeta_hat"):
        if not same(getattr(r, name), getattr(o, name)):
            return "wrong-silent", f"loaded as a result with different {name}"
    if not same(r.metrics, o.metrics) or not same(r.scenario.to_dict(), o.scenario.to_dict()):
        return "wrong-silent", "loaded as a result with different metrics or scenario"
    return "clean", "loaded equal (the corruption missed the data)"


def _judge_parquet(original, path):
    import pandas as pd

    import heli.sweep as hs

    df, refused = _load(hs.load, path)
    if refused:
        return refused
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

