"""Family "API misuse": the public functions called with what a user might
pass by mistake. The real-time classes (``Controller.step``, ``actuate``,
``reference``, ``fault_gain``, ``divergence``; ``PlantSim``'s state,
``actuate``, ``advance``) get a vector as every array-like (tuple, list,
numpy of several dtypes, strided, object) or as something else (bools,
numpy bools, text, bytes, a mapping, a set, None, a scalar, the wrong
length or shape, nested lists, complex numbers, NaN, inf); ``sweep`` gets
``resume`` without a checkpoint, flags and seeds of the wrong kind and an
executor whose futures return garbage; ``Result.to_pandas`` /
``to_xarray`` a run that diverged at t = 0; the observer a tiny ``h0``.

Clean: a good value gives the same finite answer in every form; a bad one
is a TypeError or a HeliError naming the argument (never a Rust panic, a
NaN, a silent clamp or a KeyError from inside); an ok run is finite; the
tables of a run with no records are empty tables."""

from __future__ import annotations

import math
import random
from concurrent.futures import Executor, Future

import numpy as np

from .common import TINY

TARGETS = ("step y_measured", "step hold", "step rotor_speeds", "step t", "actuate", "reference",
           "fault_gain", "divergence", "PlantSim.state", "PlantSim.actuate", "PlantSim.advance",
           "sweep arguments", "sweep executor", "diverged at t = 0", "tiny h0")
BAD = ("bools", "numpy bools", "text", "bytes", "mapping", "set", "None", "scalar", "short", "long",
       "2-D", "nested", "complex", "NaN", "inf")


def gen_misuse(rng: random.Random, n: int) -> list:
    return [(rng.choice(TARGETS), rng.choice(("good",) * 3 + BAD), rng.randrange(2**32)) for _ in range(n)]


def _forms(values: list[float], rng: random.Random) -> list:
    if len(values) == 1:  # a time: a number of any real type
        return [values[0], np.float64(values[0]), np.array(values[0]), np.float32(values[0])]
    strided = np.zeros(2 * len(values))
    strided[::2] = values
    forms = [tuple(values), list(values), np.array(values), np.array(values, dtype=np.float32),
             strided[::2], np.array(values, dtype=object), [np.float64(v) for v in values]]
    return rng.sample(forms, 3)


def _bad(kind: str, n: int, rng: random.Random) -> object:
    v = [rng.uniform(-1, 1) for _ in range(n)]
    return {"bools": [True] * n, "numpy bools": np.ones(n, dtype=bool), "text": "x" * n, "bytes": b"x" * n,
            "mapping": dict(enumerate(v)), "set": set(range(n)), "None": None, "scalar": v[0],
            "short": v[:-1], "long": v + [0.0], "2-D": np.array(v).reshape(n, 1), "nested": [[x] for x in v],
            "complex": [complex(x, 1) for x in v], "NaN": [math.nan] + v[1:],
            "inf": np.array([math.inf] + v[1:])}[kind]


def _calls(target: str):
    """(vector length, call(value) -> result, the argument's name) of a real-time target."""
    import heli
    from heli._core import PlantSim

    s = heli.measured(heli.preset("case_b_proposed"))
    c, p = heli.controller(s), PlantSim(s.to_json())
    return {"step y_measured": (2, lambda v: c.step(0.0, v), "y_measured"),
            "step hold": (2, lambda v: c.step(0.0, (0.0, 0.0), hold=v), "hold"),
            "step rotor_speeds": (2, lambda v: c.step(0.0, (0.0, 0.0), rotor_speeds=v), "rotor_speeds"),
            "step t": (1, lambda v: c.step(_scalar(v), (0.0, 0.0)), "t"),
            "actuate": (2, c.actuate, "u"), "reference": (1, lambda v: c.reference(_scalar(v)), "t"),
            "fault_gain": (1, lambda v: c.fault_gain(_scalar(v)), "t"),
            "divergence": (4, lambda v: c.divergence(0.0, v, (0.0, 0.0)), "reading"),
            "PlantSim.state": (4, lambda v: setattr(p, "state", v) or p.state, "state"),
            "PlantSim.actuate": (2, p.actuate, "u"),
            "PlantSim.advance": (2, lambda v: p.advance(v, 0.001) or p.state, "u")}[target]


def _scalar(v: object) -> object:
    """A one-number 'vector' as the scalar the time arguments take (a bad value as it is)."""
    return v[0] if isinstance(v, (list, tuple)) and len(v) == 1 else v


def _finite(result: object) -> bool:
    values = [] if result is None else list(np.ravel(np.asarray(result, dtype=object)))
    return all(isinstance(x, str) or math.isfinite(x) for x in values)


def _realtime(target: str, kind: str, rng: random.Random) -> tuple[str, str]:
    from heli.errors import HeliError

    n = _calls(target)[0]
    if kind == "good":  # numbers a float32 holds exactly, so that every dtype gives the same answer
        values = [float(np.float32(rng.uniform(-0.5, 0.5))) for _ in range(n)]
        results = [_calls(target)[1](form) for form in _forms(values, rng)]  # a fresh object per form
        if any(r != results[0] for r in results) or not _finite(results[0]):
            return "wrong-silent", f"{target}({values}): {results}"
        return "clean", "every array-like the same"
    n, call, name = _calls(target)
    legal = (kind == "scalar" and n == 1) or (kind == "NaN" and target in ("step rotor_speeds", "divergence")) \
        or (kind == "inf" and target == "divergence") \
        or (kind == "None" and target in ("step hold", "step rotor_speeds"))  # the defaults
    try:
        got = call(_bad(kind, n, rng))
    except (TypeError, HeliError) as e:
        return ("clean", f"{type(e).__name__} naming {name}") if name in str(e) else \
            ("crash", f"{target}, {kind}: {type(e).__name__} not naming {name}: {e}")
    if legal and (got is not None if target == "divergence" else _finite(got)):  # a broken limit: NaN
        return "clean", "a legal value"
    return "wrong-silent", f"{target}, {kind}: accepted, returned {got!r}"


class _Returning(Executor):
    def __init__(self, value: object) -> None:
        self.value = value

    def submit(self, fn, /, *args, **kwargs) -> Future:
        f: Future = Future()
        f.set_result(self.value)
        return f


def _sweep(target: str, kind: str, rng: random.Random) -> tuple[str, str]:
    import heli
    from heli.errors import ConfigError, HeliError
    from heli.sweep import sweep

    base = heli.preset("case_b_proposed").with_(TINY)
    if target == "sweep executor":
        name, value = "executor", _Returning(rng.choice([None, "x", 3, [], [None], [{}], [{"status": "ok"}],
                                                         [{"status": "ok", "field": "", "message": "",
                                                           "metrics": {}, "trajectory": None}]]))
    else:
        name = rng.choice(["resume", "progress", "seed"])
        value = rng.choice([True, False, "yes", 1, -1, None, 1.5, np.int64(2)])
    legal = (name == "progress" and (value is None or isinstance(value, bool))) or \
        (name == "resume" and value is False) or (name == "seed" and type(value) in (int, np.int64) and value >= 0)
    try:
        frame = sweep(base, {"observer.r1": [0.5]}, **{name: value})
    except ConfigError as e:
        if legal:
            return "wrong-silent", f"sweep({name}={value!r}): refused: {e}"
        return ("clean", "ConfigError naming it") if e.field == name else ("crash", f"{name}={value!r}: {e}")
    except HeliError as e:
        return ("clean", "HeliError: not their outcomes") if name == "executor" and "outcomes" in str(e) else \
            ("crash", f"{name}={value!r}: {type(e).__name__}: {e}")
    if legal and frame["status"].tolist() == ["ok"]:
        return "clean", "a legal value"
    return "wrong-silent", f"sweep({name}={value!r}): accepted"


def _runs(target: str, rng: random.Random) -> tuple[str, str]:
    import heli

    if target == "tiny h0":
        h0 = rng.choice([5e-324, 1e-320, 1e-310, 2.2e-308, 1e-300])
        r = heli.simulate(heli.preset("case_b_proposed").with_({**TINY, "observer.h0": h0}))
        finite = all(np.isfinite(a).all() for a in r.arrays().values())
        if r.status == "ok" and not finite:
            return "wrong-silent", f"h0 = {h0}: ok with non-finite trajectories"
        return "clean", f"{r.status} run, finite"
    r = heli.simulate(heli.preset("case_b_proposed").with_(
        {**TINY, "simulation.x0": [rng.uniform(6, 100), 0.0, 0.0, 0.0], "simulation.divergence_limit": 5.0}))
    frame, data = r.to_pandas(), r.to_xarray()
    if r.diverged and len(frame) == 0 and data.sizes["time"] == 0:
        return "clean", "empty tables"
    return "wrong-silent", f"diverged {r.diverged}, {len(frame)} rows, {data.sizes}"


def task_misuse(payload, tmp) -> tuple[str, str]:
    import warnings

    target, kind, seed = payload
    rng = random.Random(seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if target.startswith("sweep"):
            return _sweep(target, kind, rng)
        if target in ("tiny h0", "diverged at t = 0"):
            return _runs(target, rng)
        return _realtime(target, kind, rng)
