"""Family "CLI misuse": ``heli`` in a subprocess, used as people do by
mistake. Its standard output closed early (``heli scenarios | head -1``):
clean is exit 0 or 141 with no traceback or complaint on stderr. Bad options and values:
exit 2 and one error line. A preset name that is also a file here: the bare
name is exit 2 saying how to choose, ``./NAME`` takes the file,
``preset:NAME`` the preset. ``heli log export --out`` an existing log: kept
unless ``--force``. A bad ``--scheduler`` address: exit 2 and one line. A
``heli run`` refused at start-up (a negative ``--seed``, ``--backend
quanser`` without Quanser's library) leaves no log. A setting that warns:
each warning one line, ``heli: warning: <Category>: <message>``, no path of
heli's. Never a traceback."""

from __future__ import annotations

import random
import shutil
import subprocess
from pathlib import Path

from .common import TINY, finish, heli_cmd, short, spawn

KINDS = ("pipe closed early", "bad options", "preset or file", "log export over a log", "bad scheduler",
         "warnings")
RUN = ["--backend", "virtual", "--clock", "simulated", "--duration", "0.05", "--quiet"]
BAD = [["sweep", "{spec}", "--out", "o.parquet", "--workers", "0"], ["sweep", "{spec}", "--out", "o.parquet",
       "--workers", "abc"], ["sweep", "{spec}", "--out", "o.parquet", "--max-runs", "0"],
       ["sweep", "{spec}", "--out", "o.parquet", "--max-runs", "2"], ["sweep", "{spec}", "--out", "o.xlsx"],
       ["sweep", "{spec}"], ["log", "export", "{log}", "--to", "xls"], ["log", "export", "{log}"],
       ["log", "export", "nope.helilog", "--to", "csv"], ["simulate"], ["simulate", "nope"],
       ["simulate", "{scenario}", "--plot"], ["run", "exp_b_proposed", "--rate", "abc", *RUN],
       ["run", "exp_b_proposed", "--rate", "1e9", *RUN], ["run", "exp_b_proposed", "--duration", "-1"],
       ["plot-sweep", "{log}", "--hist", "x"], ["identify"], ["identify", "{log}"], ["nope"], ["-vvvv"],
       ["scenarios", "--out", "x"], ["sweep", "{spec}", "--out", "o.parquet", "--scheduler"],
       ["run", "exp_b_proposed", "--seed", "-1", *RUN], ["run", "exp_b_proposed", "--backend", "quanser",
       "--duration", "0.05", "--quiet"], ["plot-sweep", "{parquet}", "--hist", "tracking_rms_pst_0"],
       ["sweep", "{spec}", "--out", "o.parquet", "--max-runs", "-1"]]
ADDRESSES = ["garbage", "", "tcp://", "tcp://[::1", "tcp://host:port", "tcp://a b:1", "http://x:1/y", ":8786",
             "tcp://127.0.0.1:99999", "tcp://127.0.0.1:1"]
PRESETS = ("exp_b_proposed", "case_b_proposed", "exp_c_proposed_measured")


def gen_cli(rng: random.Random, n: int) -> list:
    return [(rng.choice(KINDS), rng.randrange(2**32)) for _ in range(n)]


def _one_line(err: str) -> bool:
    lines = [line for line in err.splitlines() if line.strip()]
    return bool(lines) and "error:" in lines[-1] and "Traceback" not in err


def _pipe(rng: random.Random, where: Path, env: dict) -> tuple[str, str]:
    argv = rng.choice([["scenarios"], ["--help"], ["sweep", "--help"], ["simulate", env["scenario"]]])
    k = rng.choice([0, 0, 1, 10, 100, 1000])
    p = subprocess.Popen(heli_cmd() + argv, cwd=where, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.read(k) if k else None
    p.stdout.close()
    try:
        code = p.wait(60)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
        p.stderr.close()
        return "hang", f"heli {' '.join(argv)} | head -c {k}: no exit in 60 s"
    err = p.stderr.read().decode(errors="replace")
    p.stderr.close()
    noise = [w for w in ("Traceback", "Exception ignored", "BrokenPipe") if w in err]
    if code in (0, 141) and not noise:  # heli's own warnings (an inert network, ...) may come first
        return "clean", f"exit {code}"
    kind = "crash" if noise else "wrong-silent"
    return kind, f"heli {' '.join(argv)} | head -c {k}: exit {code}: {short(err)}"


def _bad(rng: random.Random, where: Path, env: dict) -> tuple[str, str]:
    argv = [a.format(**env) for a in rng.choice(BAD)]
    code, out, err = finish(spawn(argv, where), 60)
    left = [p.name for p in where.iterdir()]
    if left and argv[0] == "run":
        return "wrong-silent", f"heli {' '.join(argv)}: refused (exit {code}) but left {left}"
    if "pst_0" in argv and "did you mean 'tracking_rms_post_0'" not in err:
        return "wrong-silent", f"heli {' '.join(argv)}: no did-you-mean: {short(err)}"
    if code == 2 and _one_line(err):
        return "clean", "exit 2, one error line"
    if code == 0 and argv[:1] == ["-vvvv"]:
        return "crash", f"heli {argv}: exit 0"
    kind = "crash" if "Traceback" in err else ("hang" if code is None else "wrong-silent")
    return kind, f"heli {' '.join(argv)}: exit {code}: {short(err)}"


def _ambiguous(rng: random.Random, where: Path, env: dict) -> tuple[str, str]:
    import heli

    name = rng.choice(PRESETS)
    valid = rng.random() < 0.6
    if valid:
        heli.preset("case_b_proposed").with_({**TINY, "name": "the_file"}).save(where / name)
    else:
        (where / name).write_text("not = [a scenario")
    form = rng.choice(["bare", "./", "preset:"])
    if form == "preset:":
        log = where / "p.helilog"
        code, out, err = finish(spawn(["run", f"preset:{name}", *RUN, "--log", str(log)], where), 60)
        if code == 0 and heli.load_log(log).scenario.name == name:
            return "clean", "preset:NAME took the preset"
        return ("crash" if "Traceback" in err else "wrong-silent"), f"preset:{name}: exit {code}: {short(err)}"
    spec = name if form == "bare" else f"./{name}"
    code, out, err = finish(spawn(["simulate", spec], where), 60)
    if form == "bare":
        if code == 2 and _one_line(err) and f"./{name}" in err and f"preset:{name}" in err:
            return "clean", "the bare name: how to choose"
        return ("crash" if "Traceback" in err else "wrong-silent"), f"{name} (a file too): exit {code}: {short(err)}"
    if valid and code == 0 and "the_file:" in out:
        return "clean", "./NAME took the file"
    if not valid and code == 2 and _one_line(err) and name in err:
        return "clean", "./NAME: the file's error"
    return ("crash" if "Traceback" in err else "wrong-silent"), f"./{name}: exit {code}: {short(err + out)}"


def _export(rng: random.Random, where: Path, env: dict) -> tuple[str, str]:
    target = where / rng.choice(["other.helilog", "other.parquet", "other.csv"])
    shutil.copy(env["log"], target)
    before = target.read_bytes()
    force = rng.random() < 0.4
    argv = ["log", "export", env["log"], "--to", rng.choice(["parquet", "csv", "mat"]), "--out", str(target)]
    code, out, err = finish(spawn(argv + (["--force"] if force else []), where), 60)
    if "Traceback" in err:
        return "crash", f"{argv}: {short(err)}"
    if force:
        return ("clean", "forced: replaced") if code == 0 and target.read_bytes() != before else \
            ("wrong-silent", f"--force: exit {code}, changed {target.read_bytes() != before}")
    if code == 2 and _one_line(err) and target.read_bytes() == before and "--force" in err:
        return "clean", "refused, the log kept"
    return "data lost" if target.read_bytes() != before else "wrong-silent", f"{argv}: exit {code}: {short(err)}"


def _scheduler(rng: random.Random, where: Path, env: dict) -> tuple[str, str]:
    address = rng.choice(ADDRESSES)
    code, out, err = finish(spawn(["sweep", env["spec"], "--out", str(where / "o.parquet"), "--scheduler",
                                   address], where), 90)
    if code == 2 and _one_line(err) and "--scheduler" in err:
        return "clean", "exit 2, one error line"
    return ("crash" if "Traceback" in err else "wrong-silent"), f"--scheduler {address!r}: exit {code}: {short(err)}"


def _warnings(rng: random.Random, where: Path, env: dict) -> tuple[str, str]:
    import heli

    t_end = rng.choice([0.05, 0.1, 0.2])  # before the fault: a SuspiciousSettingWarning
    heli.preset(rng.choice(PRESETS)).with_({**TINY, "simulation.t_end": t_end, "fault.Tf": 1.0}).save(
        where / "w.toml")
    code, out, err = finish(spawn(["simulate", "w.toml"], where), 60)
    lines = [line for line in err.splitlines() if line.strip()]
    if code == 0 and lines and all(line.startswith("heli: warning: ") for line in lines) \
            and ".py" not in err:
        return "clean", "one line per warning"
    return ("crash" if "Traceback" in err else "wrong-silent"), f"simulate t_end {t_end}: exit {code}: {short(err)}"


def probe_cli(tries: list, tmp: Path, env: dict) -> list:
    run = {"pipe closed early": _pipe, "bad options": _bad, "preset or file": _ambiguous,
           "log export over a log": _export, "bad scheduler": _scheduler, "warnings": _warnings}
    results = []
    for i, (kind, seed) in enumerate(tries):
        where = tmp / f"cli{i}"
        where.mkdir(parents=True)
        try:
            results.append(run[kind](random.Random(seed), where, env))
        finally:
            shutil.rmtree(where, ignore_errors=True)
    return results
