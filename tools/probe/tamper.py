"""Families "tampered checkpoint + --resume" and "two sweeps on one checkpoint".

A complete checkpoint of a 6-run sweep (three parts of two runs: ok,
diverged, invalid) is copied and tampered with: bytes flipped, truncated or
zeroed; a metric changed under the old digest; parts rewritten with a digest
made afresh but content heli never writes (a duplicated, out-of-range,
negative or string run index, a dropped or extra column, a bogus or invalid
status, an infinite metric, a divergence on an ok row); a stray copy of a
part under another's name or claiming another's runs; a part deleted. Then
the sweep is resumed from it. Clean: the resumed table is the uninterrupted
one exactly (a bad part is run again, never merged); anything else that
loads is wrong-silent. (A part crafted with a fresh digest and plausible
numbers cannot be told from one heli wrote, and is not drawn: the digest
guards against damage, the checks against nonsense.)

Two ``heli sweep --resume`` are then started on one interrupted checkpoint,
a random instant apart. Clean: each exits 0, or 2 with one line naming the
process that holds the checkpoint, at least one finishes, and its table is
the uninterrupted one."""

from __future__ import annotations

import random
import shutil
import time
from pathlib import Path

from .common import TINY, finish, short, spawn

SPEC = """\
base = "base.toml"
chunk_size = 2

[vary]
"simulation.divergence_limit" = [1000.0, 0.05]
"observer.r1" = [0.8, 1.2, -1.0]
"""
METRIC = "metrics.tracking_rms_post_0"


def make_reference(where: Path) -> dict:
    """The spec, a complete checkpoint of it and its uninterrupted table."""
    import heli
    import heli.sweep as hs

    where.mkdir(parents=True, exist_ok=True)
    heli.preset("case_b_proposed").with_(TINY).save(where / "base.toml")
    (where / "spec.toml").write_text(SPEC)
    spec = hs.load_spec(where / "spec.toml")
    table = hs.sweep(**spec.kwargs(), workers=1, checkpoint=where / "ref.parts")
    hs.save(table, where / "ref.parquet")
    return {"spec": str(where / "spec.toml"), "parts": str(where / "ref.parts"), "table": str(where / "ref.parquet")}


def gen_tamper(rng: random.Random, n: int) -> list:
    return [rng.randrange(2**32) for _ in range(n)]


def _rewrite(part: Path, change, redigest: bool = True) -> None:
    import pyarrow.parquet as pq

    try:
        from heli.sweep.checkpoint import _digest
    except ImportError:  # a heli whose parts carry no digest
        _digest = None
    table = pq.read_table(part)
    old = table.schema.metadata or {}
    new = change(table.replace_schema_metadata(None))
    if _digest is None:
        pq.write_table(new, part)
        return
    pq.write_table(new.replace_schema_metadata({b"heli.sha256": _digest(new) if redigest
                                                else old.get(b"heli.sha256", b"")}), part)


def _set(table, name: str, values, type_=None):
    import pyarrow as pa

    i = table.column_names.index(name)
    return table.set_column(i, name, pa.array(values, type_ or table.schema.field(name).type))


def _structural(rng: random.Random, part: Path) -> str:
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        t = pq.read_table(part)
    except Exception:  # noqa: BLE001 - damaged by a first tamper: left so
        return "(a part damaged before)"
    rows, runs, status = t.num_rows, t.column("run").to_pylist(), t.column("status").to_pylist()
    choices = {
        "a duplicated run index": (lambda t: _set(t, "run", [runs[0]] * rows)) if rows > 1 else None,
        "a run index of 10**6": lambda t: _set(t, "run", [10**6 + k for k in range(rows)]),
        "a negative run index": lambda t: _set(t, "run", [-1 - k for k in range(rows)]),
        "string run indices": lambda t: _set(t, "run", [str(r) for r in runs], pa.string()),
        "a dropped metric column": lambda t: t.drop_columns([rng.choice([c for c in t.column_names
                                                                         if c.startswith("metrics.")])]),
        "a dropped status column": lambda t: t.drop_columns([rng.choice(["status", "field", "message"])]),
        "an extra metric column": lambda t: t.append_column("metrics.speed", pa.array([1.0] * rows)),
        "an extra text column": lambda t: t.append_column("note", pa.array(["x"] * rows)),
        "a bogus status": lambda t: _set(t, "status", [rng.choice(["fine", "", "OK"])] * rows),
        "a saved invalid run": lambda t: _set(t, "status", ["invalid"] * rows),
        "an infinite metric": lambda t: _set(t, METRIC, [rng.choice([float("inf"), -float("inf")])] * rows),
        "a divergence on an ok row": (lambda t: _set(t, "metrics.t_diverged", [0.01] * rows))
        if "ok" in status else None,
        "a metric changed under the old digest": (lambda t: _set(t, METRIC, [v + 1.0 for v in
                                                                           t.column(METRIC).to_pylist()]))
        if "ok" in status else None,
    }
    name = rng.choice(sorted(k for k, v in choices.items() if v is not None))
    _rewrite(part, choices[name], redigest=name != "a metric changed under the old digest")
    return name


def _tamper(rng: random.Random, parts: Path) -> str:
    files = sorted(parts.glob("part-*.parquet"))
    part = rng.choice(files)
    c = rng.random()
    if c < 0.35:
        raw = bytearray(part.read_bytes())
        at = rng.randrange(len(raw))
        how = rng.choice(["flip", "truncate", "zero"])
        if how == "flip":
            raw[at] ^= 1 << rng.randrange(8)
        elif how == "truncate":
            del raw[at:]
        else:
            raw[at:at + 64] = bytes(len(raw[at:at + 64]))
        part.write_bytes(bytes(raw))
        return f"{part.name}: bytes {how} at {at}"
    if c < 0.8:
        return f"{part.name}: {_structural(rng, part)}"
    if c < 0.9:
        other = rng.choice([f for f in files if f != part])
        shutil.copy(part, other)
        return f"{part.name} copied over {other.name}"
    if c < 0.95:
        import pyarrow.parquet as pq

        try:
            runs = pq.read_table(part).column("run").to_pylist()
        except Exception:  # noqa: BLE001 - damaged by a first tamper
            return "(a part damaged before)"
        stray = parts / f"part-{min(runs) + 1:09d}.parquet"
        shutil.copy(part, stray)
        _rewrite(stray, lambda t: _set(t, "run", [min(runs) + 1 + k for k in range(t.num_rows)]))
        return f"a stray part claiming runs from {min(runs) + 1}"
    part.unlink()
    return f"{part.name} deleted"


def task_tamper(payload, tmp: Path):
    import pandas as pd

    import heli.sweep as hs

    seed, ref = payload
    rng = random.Random(seed)
    parts = tmp / "tamper.parts"
    shutil.rmtree(parts, ignore_errors=True)
    shutil.copytree(ref["parts"], parts)
    (parts / "_lock").unlink(missing_ok=True)
    done = [_tamper(rng, parts) for _ in range(rng.randint(1, 2))]
    spec = hs.load_spec(ref["spec"])
    try:
        back = hs.sweep(**spec.kwargs(), workers=1, checkpoint=parts, resume=True)
    finally:
        shutil.rmtree(parts, ignore_errors=True)
    whole = hs.load(ref["table"])
    try:
        pd.testing.assert_frame_equal(back, whole, check_exact=True)
    except AssertionError as e:
        return "wrong-silent", f"{'; '.join(done)}: merged into the table: {short(e, 200)}"
    return "clean", "run again, the table the uninterrupted one"


def probe_two(rng: random.Random, n: int, tmp: Path, ref: dict) -> list:
    import pandas as pd

    import heli
    import heli.sweep as hs

    whole = hs.load(ref["table"])
    results = []
    for i in range(n):
        where = tmp / f"two{i}"
        where.mkdir(parents=True)
        for name in ("spec.toml", "base.toml"):
            shutil.copy(Path(ref["spec"]).with_name(name), where / name)
        parts = where / "r.parquet.parts"
        shutil.copytree(ref["parts"], parts)
        (parts / "_lock").unlink(missing_ok=True)
        for part in rng.sample(sorted(parts.glob("part-*.parquet")), rng.randint(1, 3)):
            part.unlink()  # interrupted: these runs are still to do
        gap = rng.uniform(0.0, 0.5)
        argv = ["sweep", "spec.toml", "--out", "r.parquet", "--resume", "--workers", "1"]
        a = spawn(argv, where)
        time.sleep(gap)
        b = spawn(argv, where)
        outs = [finish(p, 120) for p in (a, b)]
        desc = f"two --resume {gap:.2f} s apart"
        codes = [code for code, _, _ in outs]
        if None in codes:
            results.append(("hang", f"{desc}: exits {codes}"))
            continue
        bad = [err for code, _, err in outs if code not in (0, 2) or "Traceback" in err
               or code == 2 and ("in use by process" not in err or err.strip().count("\n") > 0)]
        if bad or 0 not in codes:
            results.append(("crash", f"{desc}: exits {codes}: {short(bad[0] if bad else outs[0][2])}"))
            continue
        try:
            pd.testing.assert_frame_equal(hs.load(where / "r.parquet"), whole, check_exact=True)
        except (AssertionError, heli.HeliError) as e:
            results.append(("data lost", f"{desc}: the table: {short(e)}"))
            continue
        results.append(("clean", "one waited its turn" if 2 in codes else "one after the other"))
        shutil.rmtree(where, ignore_errors=True)
    return results
