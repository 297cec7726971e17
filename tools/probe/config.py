"""Families "config fuzz" (random override sets on presets, simulated when
valid) and "random TOML" (files for ``heli.load_scenario``): the module
docstring of :mod:`tools.probe` says what each does and what is clean."""

from __future__ import annotations

import math
import random
from pathlib import Path

from .common import PRESETS, SHORT, WORDS, names_key, number, same, value
from .common import text as random_text
from scenario_paths import get, leaves, near  # noqa: E402 - the fuzz test's, shared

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
        if names_key(e, list(overrides)):
            return "clean", "refused"
        return "crash", f"{type(e).__name__} naming no field: {e}"
    try:
        r = heli.simulate(s)
    except heli.HeliError as e:
        if names_key(e, list(overrides)):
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
                overrides[key] = value(rng)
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
                table[sec] = v if sec != "name" or rng.random() < 0.5 else rng.choice(WORDS)
            try:
                text = tomli_w.dumps(table)
            except Exception:  # noqa: BLE001 - something tomli_w cannot write: plain text then
                text = repr(table)
            out.append(text.encode("utf-8", "surrogatepass"))
        elif c < 0.45:
            out.append(random_text(rng, 80).encode("utf-8", "surrogatepass"))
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
        return number(rng)  # ints beyond 64 bits too: tomli_w writes them, tomllib reads them
    if c < 0.7:
        return rng.choice(WORDS).replace("\0", "")
    if c < 0.8:
        return rng.random() < 0.5
    return [rng.uniform(-5, 5) for _ in range(rng.randint(0, 5))]

