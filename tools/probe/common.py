"""What the probe's families share: the tree, the short scenarios, deep
equality, the rule for an error that names its key, random values and words,
and the ``heli`` command in a subprocess."""

from __future__ import annotations

import inspect
import math
import random
import struct
import subprocess
import sys
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOUBLE = ROOT / "tests" / "quanser_double"
if str(ROOT / "tests") not in sys.path:
    sys.path.insert(0, str(ROOT / "tests"))

CATEGORIES = ("clean", "wrong-silent", "crash", "hang", "data lost")

SHORT = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.max_steps": 20_000}
PRESETS = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation", "exp_b_proposed",
           "case_b_proposed_measured", "case_4_1", "exp_c_proposed_measured")
TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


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



def names_key(e, keys) -> bool:
    """The rule of tests/test_fuzz.py: the error's field is in its message or
    is one of the keys set (or, for an error without a field, a key is named)."""
    field = getattr(e, "field", None)
    msg = str(e)
    if field is not None:
        return bool(field) and field in msg or field in keys
    return any(k.split("[")[0] in msg for k in keys if k)



WORDS = ("truth", "zero", "innovation", "estimate", "grid", "diagonal", "explicit", "sampled",
          "continuous", "printed", "corrected", "lyapunov", "consistent", "observer", "regressor",
          "paper", "nominal", "command", "filter", "analytic", "proposed", "comparison", "", "../x",
          "/etc/passwd", "..", "nul\0", "x" * 200, "1e3", "nan", "true")
SPECIAL = (0, 1, -1, 0.0, -0.0, 1e-12, -1e-12, 1e12, 1e308, -1e308, 5e-324, 10**400, -10**400,
            10**30, 2**63, 2**64 + 1, 55, 256, 4, 50, 51, float("nan"), float("inf"), float("-inf"))




def number(rng: random.Random):
    c = rng.random()
    if c < 0.4:
        return rng.choice(SPECIAL)
    if c < 0.6:
        return rng.uniform(-10, 10)
    if c < 0.8:
        return rng.randint(-10**6, 10**6)
    return rng.uniform(-1, 1) * 10 ** rng.randint(-30, 30)


def text(rng: random.Random, n: int) -> str:
    pool = "abcxyz019_.-/\\ \t\"'=[]{}#,\n\0é€\U0001f600\udc80"
    return "".join(rng.choice(pool) for _ in range(rng.randint(0, n)))


def value(rng: random.Random):
    c = rng.random()
    if c < 0.35:
        return number(rng)
    if c < 0.42:
        return rng.random() < 0.5
    if c < 0.55:
        return rng.choice(WORDS)
    if c < 0.62:
        return text(rng, 8)
    if c < 0.82:
        return [number(rng) for _ in range(rng.choice([0, 1, 2, 3, 4, 5, 8, 9, 256]))]
    if c < 0.9:
        return [[number(rng) for _ in range(rng.randint(0, 4))] for _ in range(rng.randint(0, 4))]
    if c < 0.95:
        return {rng.choice(["a", "enabled", "pitch", "layout"]): number(rng) for _ in range(rng.randint(0, 2))}
    return None







def heli_cmd() -> list[str]:
    exe = Path(sys.executable).parent / "heli"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "heli.cli"]


def spawn(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(heli_cmd() + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def finish(p: subprocess.Popen, timeout: float) -> tuple[int | None, str, str]:
    try:
        out, err = p.communicate(timeout=timeout)
        return p.returncode, out, err
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        return None, out, err



def error_names(e: BaseException, path: Path) -> bool:
    """Whether a HeliError names ``path`` (or its file name) in its message."""
    return str(path) in str(e) or path.name in str(e)


#: The log's bytes as docs/realtime.md documents them (the probe writes its
#: own, not through heli's writer).
LOG_MAGIC = b"HELILOG\x01"
LOG_FRAME = struct.Struct("<cII")


def log_frame(kind: bytes, payload: bytes) -> bytes:
    return LOG_FRAME.pack(kind, len(payload), zlib.crc32(payload)) + payload


def call_with(function, *args, **options):
    """``function(*args, **options)``, leaving out the options it does not
    take (so that the probe runs on earlier versions of heli too)."""
    known = inspect.signature(function).parameters
    return function(*args, **{k: v for k, v in options.items() if k in known})
