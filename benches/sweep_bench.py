"""Sweep throughput (a benchmark, not a test): runs per second of the Case B
preset over its full 30 s on 1 and on 2 worker threads, the scaling
efficiency, and the overhead of the Dask path (a 2-process LocalCluster on
localhost) against the local one. Prints medians of ``--repeats`` repeats and
a Markdown table for BENCHMARKS.md.

    python benches/sweep_bench.py [--runs 4] [--repeats 3] [--t-end 30]
    python benches/sweep_bench.py --monte-carlo [--runs 8] [--repeats 3]
    python benches/sweep_bench.py --mixed [--repeats 3]

``--monte-carlo`` measures instead the metrics-only Monte Carlo of Case B:
runs per CPU-second of a ``keep="metrics"`` sweep on one worker for each
integrator setting of :data:`MONTE_CARLO`, and the largest relative error of
any metric of its first run against RK4 at dt = 2.5e-5 (corners located),
the reference of ``benches/integrator_bench.py``.

``--mixed`` measures how many of the cores one ``run_batch`` call keeps busy
on runs of very different lengths: the quick reproduction's 201 distinct
runs, longest first, shuffled and shortest first.

Needs heli installed with the ``sweep`` extra (dask.distributed)."""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from functools import partial

import heli
from heli.sweep import sweep


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _timed(fn) -> tuple[float, float]:
    """Wall and CPU time (this process, every thread) of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


#: The integrator settings of ``--monte-carlo``, over the preset's own.
MONTE_CARLO = {
    "RK4 dt 1e-4 (the preset)": {},
    "dp5 rtol 1e-6": {"simulation.integrator": "dp5", "simulation.rtol": 1e-6},
    "dp5 rtol 1e-5": {"simulation.integrator": "dp5", "simulation.rtol": 1e-5},
}


def monte_carlo(runs: int, repeats: int, t_end: float) -> None:
    """Runs per CPU-second of a metrics-only sweep of Case B on one worker,
    per integrator setting (median of the repeats, taken round-robin), and
    each setting's worst metric error against RK4 at dt = 2.5e-5."""
    import warnings

    from integrator_bench import REFERENCES, components, errors, worst

    warnings.simplefilter("ignore")  # the inert-network warnings are not the subject here
    base = heli.preset("case_b_proposed").with_({"simulation.t_end": t_end})
    r1 = base.observer.r1
    vary = {"observer.r1": [r1 * (1 + 1e-9 * k) for k in range(runs)]}
    ref = components(heli.simulate(base.with_(REFERENCES["RK4 dt 2.5e-5"])).metrics)
    cpu: dict[str, list[float]] = {name: [] for name in MONTE_CARLO}
    for _ in range(repeats):
        for name, over in MONTE_CARLO.items():
            scenario = base.with_(over)
            cpu[name].append(_timed(partial(sweep, scenario, vary, workers=1, chunk_size=runs))[1] / runs)
    # The first run of each sweep is the base itself (r1 unchanged).
    first = {name: heli.simulate(base.with_(over)).metrics for name, over in MONTE_CARLO.items()}
    print("| integrator (metrics only, 1 worker) | CPU s per run | runs per CPU-s | worst metric error vs RK4 dt 2.5e-5 |")
    print("|---|---:|---:|---|")
    for name in MONTE_CARLO:
        c = statistics.median(cpu[name])
        e, metric = worst(errors(components(first[name]), ref))
        print(f"| {name} | {c:.3f} | {1 / c:.2f} | {e:.1e} ({metric}) |")


def mixed(repeats: int) -> None:
    """Cores kept busy (CPU / wall, median of the repeats) by one
    ``run_batch`` call on every core over runs of mixed lengths, per order."""
    import random

    from heli._core import run_batch
    from heli.reproduce.planning.assemble import plan

    runs = list(plan(quick=True).runs.values())
    orders = {"longest first": sorted(runs, key=lambda r: -r.cost),
              "shuffled": random.Random(1).sample(runs, len(runs)),
              "shortest first": sorted(runs, key=lambda r: r.cost)}
    print(f"| order ({len(runs)} runs, {os.cpu_count()} workers) | CPU s | wall s | cores busy |")
    print("|---|---:|---:|---:|")
    for name, ordered in orders.items():
        jsons = [r.scenario.to_json() for r in ordered]
        wall, cpu = zip(*(_timed(partial(run_batch, jsons)) for _ in range(repeats)))
        w, c = statistics.median(wall), statistics.median(cpu)
        print(f"| {name} | {c:.1f} | {w:.1f} | {c / w:.2f} |")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=4, help="runs per measurement (default 4)")
    p.add_argument("--repeats", type=int, default=3, help="repeats per figure; medians are reported")
    p.add_argument("--t-end", type=float, default=30.0, help="horizon of each run, s (default 30)")
    p.add_argument("--tiny", type=int, default=40, help="1 ms runs for the per-run Dask overhead")
    p.add_argument("--monte-carlo", action="store_true",
                   help="runs per CPU-second of a metrics-only Case B sweep, per integrator setting")
    p.add_argument("--mixed", action="store_true",
                   help="cores kept busy by one run_batch call over runs of mixed lengths")
    args = p.parse_args(argv)
    if args.mixed:
        mixed(args.repeats)
        return 0
    if args.monte_carlo:
        print(f"heli {heli.__version__}, Python {platform.python_version()}, {_cpu()}, {os.cpu_count()} logical "
              f"cores, load average before {os.getloadavg()[0]:.2f}; Case B, t_end = {args.t_end:g} s, "
              f"{args.runs} runs per sweep, median of {args.repeats}", flush=True)
        monte_carlo(args.runs, args.repeats, args.t_end)
        print(f"load average after {os.getloadavg()[0]:.2f}")
        return 0

    base = heli.preset("case_b_proposed").with_({"simulation.t_end": args.t_end})
    # The same work in every run, but no two runs identical: Dask's executor is
    # pure by default and would compute identical chunks only once.
    r1 = base.observer.r1
    vary = {"observer.r1": [r1 * (1 + 1e-9 * k) for k in range(args.runs)]}
    tiny = base.with_({"simulation.t_end": 1e-3})
    tiny_vary = {"observer.r1": [r1 * (1 + 1e-9 * k) for k in range(args.tiny)]}
    print(f"heli {heli.__version__}, Python {platform.python_version()}, {platform.system()} "
          f"{platform.machine()}, {_cpu()}, {os.cpu_count()} logical cores, "
          f"load average before {os.getloadavg()[0]:.2f}", flush=True)
    print(f"Case B (case_b_proposed), t_end = {args.t_end:g} s, {base.rbf.nodes} nodes, "
          f"dt = {base.simulation.dt:g} s; {args.runs} runs per measurement, median of "
          f"{args.repeats}", flush=True)

    from dask.distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None)
    paths = {
        "local, 1 worker": lambda: sweep(base, vary, workers=1, chunk_size=args.runs),
        "local, 2 workers": lambda: sweep(base, vary, workers=2, chunk_size=args.runs),
    }
    try:
        with Client(cluster) as client:
            startup = time.perf_counter() - t0
            ex = client.get_executor()
            paths["Dask LocalCluster, 2 processes x 1 thread"] = lambda: sweep(base, vary, executor=ex, chunk_size=1)
            sweep(tiny, tiny_vary, workers=2)  # warm-up: imports, presets, thread start-up
            sweep(tiny, tiny_vary, executor=ex, chunk_size=1)  # and the Dask workers' imports
            # Round-robin, so the three paths share whatever load the machine has.
            times: dict[str, list[tuple[float, float]]] = {name: [] for name in paths}
            for r in range(args.repeats):
                for name, fn in paths.items():
                    times[name].append(_timed(fn))
                    print(f"  repeat {r + 1}: {name}: {times[name][-1][0]:.2f} s", flush=True)
            tiny_local = statistics.median(_timed(lambda: sweep(tiny, tiny_vary, workers=2, chunk_size=1))[0]
                                           for _ in range(args.repeats))
            tiny_dask = statistics.median(_timed(lambda: sweep(tiny, tiny_vary, executor=ex, chunk_size=1))[0]
                                          for _ in range(args.repeats))
    finally:
        cluster.close()

    # Medians are the figures; on a shared machine the best repeat is the one
    # least disturbed by other work, so it is shown beside them.
    wall = {name: statistics.median(w for w, _ in ts) for name, ts in times.items()}
    best = {name: min(w for w, _ in ts) for name, ts in times.items()}
    cpu = {name: statistics.median(c for _, c in ts) for name, ts in times.items()}
    rate = {name: args.runs / w for name, w in wall.items()}
    top = {name: args.runs / w for name, w in best.items()}
    one, two, dname = "local, 1 worker", "local, 2 workers", "Dask LocalCluster, 2 processes x 1 thread"
    print(f"load average after {os.getloadavg()[0]:.2f}")
    print()
    print("| path | runs/s (median) | wall s per run | vs 1 worker | runs/s (best repeat) | vs 1 worker "
          "| CPU s per run in this process |")
    print("|---|---|---|---|---|---|---|")
    for name in paths:
        print(f"| {name} | {rate[name]:.3f} | {wall[name] / args.runs:.2f} | {rate[name] / rate[one]:.2f}x "
              f"| {top[name]:.3f} | {top[name] / top[one]:.2f}x | {cpu[name] / args.runs:.2f} |")
    print()
    local2, dask = wall[two], wall[dname]
    print(f"scaling efficiency, 2 workers: {rate[two] / rate[one] / 2:.0%} (medians), "
          f"{top[two] / top[one] / 2:.0%} (best repeats)")
    print(f"Dask overhead against local (2 workers): {dask / local2 - 1:+.1%} of wall time (medians), "
          f"{best[dname] / best[two] - 1:+.1%} (best repeats); "
          f"{(tiny_dask - tiny_local) / args.tiny * 1e3:.1f} ms per chunk (from {args.tiny} 1 ms runs, "
          f"chunk_size 1); cluster start {startup:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
