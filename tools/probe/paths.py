"""Family "output paths": ``heli simulate --out`` with unsafe names, and
``heli run --log EXISTING`` with bad options."""

from __future__ import annotations

import contextlib
import io
import os
import random
import shutil
from pathlib import Path

from .common import TINY, short, text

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
            name = rng.choice(nasty) if rng.random() < 0.7 else text(rng, 12).replace("\udc80", "")
            out.append(("name", name, rng.choice(stems) if name == "" or rng.random() < 0.2 else "s"))
        else:
            opts = list(rng.choice(bad_opts))
            if rng.random() < 0.3:
                opts += rng.choice(bad_opts)
            out.append(("refused", opts + ["--duration", "0.05", "--watchdog", "5", "--no-overrun-budget"]
                        if rng.random() < 0.15 else opts, rng.random() < 0.6))
    return out

