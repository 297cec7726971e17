"""Family "heli sweep SIGKILL + --resume": a sweep killed at a random
instant, then resumed; the table must be the uninterrupted one."""

from __future__ import annotations

import contextlib
import random
import time
from pathlib import Path

from .common import finish, same, short, spawn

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



def sweep_reference(tmp: Path) -> tuple[Path, float]:
    """The uninterrupted sweep (its table, and its wall time)."""
    spec = tmp / "spec.toml"
    spec.write_text(SWEEP_SPEC)
    ref = tmp / "whole.parquet"
    parts = ref.with_name(ref.name + ".parts")
    t0 = time.time()
    p = spawn(["sweep", str(spec), "--out", str(ref), "--workers", "1"], tmp)
    first = None
    while p.poll() is None:
        if first is None and parts.is_dir() and any(f.name.startswith("part-") for f in parts.iterdir()):
            first = time.time() - t0
        time.sleep(0.003)
    code, out, err = finish(p, 120)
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
        p = spawn(["sweep", str(spec), "--out", str(outp), "--workers", "1"], tmp)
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
        code, out, err = finish(spawn(["sweep", str(spec), "--out", str(outp), "--workers", "1", "--resume"],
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

