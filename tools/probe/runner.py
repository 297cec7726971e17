"""The probe's run: the setup (the original files every family starts from),
each family in turn with its seeded tries (in the pool, or as subprocesses),
and the report."""

from __future__ import annotations

import argparse
import contextlib
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

from . import (
    cli_misuse, config, corrupted, hostile, misuse, paths, quanser, signals, special, sweep_kill, tamper, writes,
)
from .common import CATEGORIES, ROOT, short
from .pool import Pool
from .table import render

#: Tries per family (full run); --quick runs about a tenth (at least 1-2).
TRIES = {"config fuzz": 2240, "random TOML": 600, "corrupted result (.npz)": 200,
         "corrupted log (.helilog)": 200, "corrupted sweep (.parquet)": 200, "output paths": 60,
         "heli run SIGINT": 10, "heli run SIGTERM": 10, "heli run SIGKILL": 10,
         "heli sweep SIGKILL + --resume": 6, "Quanser double, failing writes": 30,
         "special and huge input files": 300, "crafted result / log / sweep": 300, "write failures": 300,
         "tampered checkpoint + --resume": 120, "two sweeps on one checkpoint": 6, "CLI misuse": 60,
         "API misuse": 300}
QUICK = {name: max(1 if n < 20 else 2, n // 10) for name, n in TRIES.items()} | {
    "heli run SIGINT": 2, "heli run SIGTERM": 2, "heli run SIGKILL": 2, "output paths": 8,
    "Quanser double, failing writes": 4}
#: Per-try budgets, s (a try over its budget is a hang).
BUDGET = {"fuzz": 30.0, "toml": 20.0, "file": 20.0, "paths": 30.0, "quanser": 30.0, "special": 30.0,
          "hostile": 30.0, "writes": 60.0, "tamper": 60.0, "misuse": 30.0}


@contextlib.contextmanager
def filesystems(tmp: Path) -> Iterator[dict]:
    """A full tmpfs and a read-only one (with a previous output of each
    writer in it), as root; {} elsewhere (those conditions are not drawn)."""
    made: list[Path] = []
    env: dict = {}
    try:
        if os.geteuid() == 0:
            for name, size in (("full", "64k"), ("ro", "4m")):
                where = tmp / f"fs-{name}"
                where.mkdir()
                if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                                  capture_output=True).returncode:
                    break
                made.append(where)
                env[name] = str(where)
            if len(made) == 2:
                from special_files import fill  # tests/, on the path (common)

                fill(Path(env["full"]))
                for writer, suffix in writes.WRITERS.items():
                    if writer not in writes.DIRECTORIES and writer not in ("LogWriter", "heli run --log"):
                        (Path(env["ro"]) / f"out-{writes.slug(writer)}{suffix}").write_bytes(b"old")
                subprocess.run(["mount", "-o", "remount,ro", env["ro"]], check=True)
            else:
                env = {}
        yield env
    finally:
        for where in made:
            subprocess.run(["umount", "-l", str(where)], check=False)


def setup(tmp: Path) -> dict:
    """The original files: a sweep table (and its time), a log (and heli
    run's start-up), a result, the tamper family's checkpoint, a spec."""
    import heli

    (tmp / "sweep").mkdir()
    parquet, t_ref = sweep_kill.sweep_reference(tmp / "sweep")
    log, startup = signals.make_log(tmp)
    npz = tmp / "orig.npz"
    heli.simulate(heli.preset("case_b_proposed").with_({"simulation.t_end": 0.3, "fault.Tf": 0.1})).save(npz)
    ref = tamper.make_reference(tmp / "tamper")
    scenario = tmp / "tiny.toml"
    heli.preset("case_b_proposed").with_(paths.TINY).save(scenario)
    return {"parquet": parquet, "t_ref": t_ref, "log": log, "startup": startup, "npz": npz, "tamper": ref,
            "env": {"npz": str(npz), "log": str(log), "parquet": str(parquet), "scenario": str(scenario),
                    "spec": ref["spec"]}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.probe", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="about a tenth of the tries")
    ap.add_argument("--out", default="probe.md", help="Markdown report (default probe.md)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", action="append", metavar="FAMILY", help="run only this family (repeatable)")
    args = ap.parse_args(argv)
    tries = QUICK if args.quick else TRIES
    wanted = set(args.only or TRIES)
    t_start = time.time()
    import warnings

    warnings.simplefilter("ignore")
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

    def pooled(pool: Pool, name: str, kind: str, payloads: list, note=annotated) -> None:
        if name in wanted:
            t0 = time.time()
            record(name, note(pool.run(kind, payloads, BUDGET[kind]), payloads), t0)

    try:
        print("probe: setup (sweep reference, a log, a result, a checkpoint)", file=sys.stderr, flush=True)
        t0 = time.time()
        made = setup(tmp)
        times["setup"] = time.time() - t0
        with filesystems(tmp) as fs:
            env = {**made["env"], **fs}
            run_pooled(tmp, tries, rngs, made, env, pooled)
        run_subprocesses(tmp, tries, rngs, made, wanted, record)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    report = render(table, times, time.time() - t_start, args)
    print(report)
    Path(args.out).write_text(report)
    return 0


def run_pooled(tmp: Path, tries: dict, rngs: dict, made: dict, env: dict, pooled) -> None:
    """The families that run in the pool of workers."""
    import heli

    pool = Pool(tmp)
    try:
        pooled(pool, "config fuzz", "fuzz", config.gen_fuzz(rngs["config fuzz"], tries["config fuzz"]))
        saved = tmp / "saved.toml"
        heli.preset("case_b_proposed").save(saved)
        pooled(pool, "random TOML", "toml", config.gen_toml(rngs["random TOML"], tries["random TOML"],
                                                            saved.read_text()))
        for name, path, kind in (("corrupted result (.npz)", made["npz"], "npz"),
                                 ("corrupted log (.helilog)", made["log"], "log"),
                                 ("corrupted sweep (.parquet)", made["parquet"], "parquet")):
            data, rng = path.read_bytes(), rngs[name]
            payloads = [(kind, str(path), *corrupted.corrupt(rng, data)) for _ in range(tries[name])]
            pooled(pool, name, "file", payloads, lambda res, ps: [
                (c, f"{p[2]}: {note}" if c != "clean" else note) for (c, note), p in zip(res, ps)])
        pooled(pool, "output paths", "paths", paths.gen_paths(rngs["output paths"], tries["output paths"]))
        name = "Quanser double, failing writes"
        pooled(pool, name, "quanser", quanser.gen_quanser(rngs[name], tries[name]))
        name = "special and huge input files"
        pooled(pool, name, "special", [(*p, {"npz": str(made["npz"])})
                                       for p in special.gen_special(rngs[name], tries[name])])
        name = "crafted result / log / sweep"
        originals = {"result": str(made["npz"]), "log": str(made["log"]), "sweep": str(made["parquet"])}
        pooled(pool, name, "hostile", [(*p, originals) for p in hostile.gen_hostile(rngs[name], tries[name])])
        name = "write failures"
        pooled(pool, name, "writes", [(*p, env) for p in writes.gen_writes(rngs[name], tries[name],
                                                                           "full" in env)])
        name = "tampered checkpoint + --resume"
        pooled(pool, name, "tamper", [(s, made["tamper"]) for s in tamper.gen_tamper(rngs[name], tries[name])])
        pooled(pool, "API misuse", "misuse", misuse.gen_misuse(rngs["API misuse"], tries["API misuse"]))
    finally:
        pool.close()


def run_subprocesses(tmp: Path, tries: dict, rngs: dict, made: dict, wanted: set, record) -> None:
    """The families that drive ``heli`` in subprocesses, one try at a time."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        name = f"heli run {sig.name}"
        if name in wanted:
            t0 = time.time()
            (tmp / "sig").mkdir(exist_ok=True)
            record(name, signals.probe_signal(rngs[name], sig, tries[name], tmp / "sig", made["startup"]), t0)
    families = {
        "heli sweep SIGKILL + --resume": lambda n, rng: sweep_kill.probe_sweep(
            rng, n, tmp / "sweep", made["parquet"], made["t_ref"]),
        "two sweeps on one checkpoint": lambda n, rng: tamper.probe_two(rng, n, tmp / "two", made["tamper"]),
        "CLI misuse": lambda n, rng: cli_misuse.probe_cli(cli_misuse.gen_cli(rng, n), tmp / "cli",
                                                          made["env"]),
    }
    for name, probe in families.items():
        if name in wanted:
            t0 = time.time()
            record(name, probe(tries[name], rngs[name]), t0)


if __name__ == "__main__":  # pragma: no cover
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
