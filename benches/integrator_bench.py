"""Accuracy per CPU-second of the continuous mode's integrators (a benchmark,
not a test): fixed-step RK4 at dt = 1e-4 and 1e-3 and the adaptive
Dormand-Prince pair at rtol = 1e-6 and 1e-8, on Case B (both controllers),
Case C (no compensation; its proposed run is Case B's) and the Section V
settings (in the continuous mode: the adaptive pair does not run the sampled
mode). For each: the CPU time of ``heli.simulate`` (median of ``--repeats``)
and the largest relative error of any metric component against two converged
references: RK4 at dt = 2.5e-5 (the issue's) and the pair at rtol = 1e-12,
atol = 1e-13 (converged: within 1e-5 of rtol = 1e-11, atol = 1e-12, on the
comparison controller's peaks). Where they differ, the first reference's own error shows: RK4's
stages miss the top of the spike after Tf, by 0.45 % for the comparison
controller at dt = 2.5e-5 and still 0.02 % at 6.25e-6.

    python benches/integrator_bench.py [--horizon 30] [--repeats 3] [--out integrator.json]
    python benches/integrator_bench.py --presets all --candidates "RK4 dt 1e-4,dp5 rtol 1e-8"
    python benches/integrator_bench.py --presets all --repeats 1 \
        --candidates "RK4 dt 1e-4,RK4 dt 1e-4 across corners" [--out corners.json]
    python benches/integrator_bench.py --summarise half1.json,half2.json \
        --candidates "RK4 dt 1e-4,RK4 dt 1e-4 across corners"

``--presets all`` takes every preset that runs in the continuous mode (the
measured forms included), for the question of the default integrator. RK4
locates the actuator's corners (`simulation.corner_events`, the default)
unless its label says "across corners". With two candidates a head-to-head
table follows: on how many metric components, and presets, each is the
closer to each reference.

Prints a Markdown table for BENCHMARKS.md; ``--out`` also writes every
figure (each metric's error included) as JSON."""

from __future__ import annotations

import argparse
import json
import statistics
import time
import warnings
from pathlib import Path

import heli

PRESETS = ("case_b_proposed", "case_b_comparison", "case_c_no_compensation", "exp_b_proposed")
REFERENCES = {
    "RK4 dt 2.5e-5": {"simulation.integrator": "rk4", "simulation.dt": 2.5e-5, "simulation.corner_events": True},
    "dp5 rtol 1e-12": {"simulation.integrator": "dp5", "simulation.rtol": 1e-12, "simulation.atol": 1e-13},
    "RK4 dt 2.5e-5 across corners": {"simulation.integrator": "rk4", "simulation.dt": 2.5e-5,
                                     "simulation.corner_events": False},
}
CANDIDATES = {
    "RK4 dt 1e-4": {"simulation.integrator": "rk4", "simulation.dt": 1e-4, "simulation.corner_events": True},
    "RK4 dt 1e-4 across corners": {"simulation.integrator": "rk4", "simulation.dt": 1e-4,
                                   "simulation.corner_events": False},
    "RK4 dt 1e-3": {"simulation.integrator": "rk4", "simulation.dt": 1e-3, "simulation.corner_events": True},
    "dp5 rtol 1e-6": {"simulation.integrator": "dp5", "simulation.rtol": 1e-6},
    "dp5 rtol 1e-8": {"simulation.integrator": "dp5", "simulation.rtol": 1e-8},
    "dp5 rtol 1e-7 atol 1e-7": {"simulation.integrator": "dp5", "simulation.rtol": 1e-7, "simulation.atol": 1e-7},
    "dp5 rtol 1e-8 atol 1e-8": {"simulation.integrator": "dp5", "simulation.rtol": 1e-8, "simulation.atol": 1e-8},
}
# Metrics that are not numbers of the trajectory (flags, the diverged record).
SKIP = {"diverged", "t_diverged", "diverged_reason", "diverged_value", "diverged_bound", "t_last"}
# Below this a reference component is taken as zero and its error is absolute:
# the measured forms' observer errors are round-off (1e-15 to 1e-11), exact by
# construction, and their relative differences say nothing of the integrator.
TINY = 1e-7


def components(metrics: dict) -> dict[str, float]:
    """Every metric component by name; a diverged run (metrics None) by the
    time it diverged, which its candidates must match."""
    if metrics["diverged"]:
        return {"t_diverged": float(metrics["t_diverged"])}
    out = {}
    for name, value in metrics.items():
        if name in SKIP or value is None:
            continue
        values = value if isinstance(value, (list, tuple)) else [value]
        for i, v in enumerate(values):
            if v is not None:  # None: no such quantity (e.g. no network in the comparison controller)
                out[f"{name}[{i}]" if len(values) > 1 else name] = float(v)
    return out


def errors(run: dict[str, float], ref: dict[str, float]) -> dict[str, float]:
    return {k: abs(run[k] - r) / max(abs(r), TINY) if k in run else float("inf") for k, r in ref.items()}


def worst(errs: dict[str, float]) -> tuple[float, str]:
    name = max(errs, key=errs.__getitem__)
    return errs[name], name


def timed(scenario: heli.Scenario, repeats: int) -> tuple[float, heli.Result]:
    times, result = [], None
    for _ in range(repeats):
        t = time.process_time()
        result = heli.simulate(scenario)
        times.append(time.process_time() - t)
    return statistics.median(times), result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--horizon", type=float, default=30.0, help="s of simulated time per run")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", type=Path, help="also write the figures as JSON here")
    p.add_argument("--presets", default=",".join(PRESETS), help="comma-separated preset names, or 'all'")
    p.add_argument("--references", default=",".join(list(REFERENCES)[:2]),
                   help="two, comma-separated: " + ", ".join(REFERENCES))
    p.add_argument("--candidates", default=",".join(CANDIDATES), help="comma-separated: " + ", ".join(CANDIDATES))
    p.add_argument("--summarise", help="comma-separated JSON files of earlier --out runs (say, one per core "
                   "over halves of the presets): print the head-to-head table of their two --candidates")
    args = p.parse_args()
    names = [n for n in heli.presets() if heli.preset(n).simulation.mode == "continuous"] \
        if args.presets == "all" else args.presets.split(",")
    candidates = {label: CANDIDATES[label] for label in args.candidates.split(",")}
    references = {label: REFERENCES[label] for label in args.references.split(",")}
    if len(references) != 2:
        p.error(f"--references takes two, not {args.references!r}")
    if args.summarise:
        figures = [f for path in args.summarise.split(",") for f in json.loads(Path(path).read_text())["figures"]]
        print(head_to_head(figures, list(candidates), list(references)))
        return
    warnings.simplefilter("ignore")  # the inert-network warnings are not the subject here

    figures = []
    labels = list(references)
    print(f"| preset | integrator | CPU s | largest relative metric error vs {labels[0]} (metric) "
          f"| vs {labels[1]} (metric) |")
    print("|---|---|---:|---|---|")
    for name in names:
        base = heli.preset(name).with_({"simulation.t_end": args.horizon, "simulation.mode": "continuous"})
        refs = {label: components(timed(base.with_(over), 1)[1].metrics) for label, over in references.items()}
        figures.append({"preset": name, "integrator": f"{labels[0]} against {labels[1]}",
                        "errors": {labels[1]: errors(refs[labels[0]], refs[labels[1]])}})
        for label, over in candidates.items():
            cpu, run = timed(base.with_(over), args.repeats)
            errs = {ref: errors(components(run.metrics), values) for ref, values in refs.items()}
            figures.append({"preset": name, "integrator": label, "cpu_s": cpu, "errors": errs,
                            "diverged": run.metrics["diverged"]})
            cells = " | ".join("%.2e (%s)" % worst(errs[ref]) for ref in labels)
            print(f"| {name} | {label} | {cpu:.3f} | {cells} |", flush=True)
        e, m = worst(figures[-len(candidates) - 1]["errors"][labels[1]])
        print(f"| {name} | {labels[0]} (the reference) | | | {e:.2e} ({m}) |", flush=True)
    if len(candidates) == 2:
        print()
        print(head_to_head(figures, list(candidates), labels))
    if args.out:
        args.out.write_text(json.dumps({"horizon": args.horizon, "figures": figures}, indent=1))


def head_to_head(figures: list[dict], pair: list[str], labels: list[str]) -> str:
    """With two candidates: against each reference, the metric components
    (peaks apart from the rest: a spike's peak is resolved only by the step)
    on which each is the closer by more than 1 %, and the presets on which
    each has the smaller worst non-peak error."""
    runs = {}
    for f in figures:
        if f["integrator"] in pair:
            runs.setdefault(f["preset"], {})[f["integrator"]] = f["errors"]
    a, b = pair

    def closer(x: float, y: float) -> str:
        """Which of a (error x) and b (error y) is the closer by more than 1 %."""
        return a if x < 0.99 * y else b if y < 0.99 * x else "tie"

    lines = [f"| against | components | {a} closer | {b} closer | within 1 % | presets: {a} better worst | {b} better worst |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for ref in labels:
        for kind in ("non-peak", "peak"):
            count = {a: 0, b: 0, "tie": 0}
            best = {a: 0, b: 0, "tie": 0}
            for errs in runs.values():
                ea, eb = errs[a][ref], errs[b][ref]
                keys = [k for k in ea if k.startswith("peak") == (kind == "peak")]
                for k in keys:
                    count[closer(ea[k], eb[k])] += 1
                best[closer(max((ea[k] for k in keys), default=0.0), max((eb[k] for k in keys), default=0.0))] += 1
            lines.append(f"| {ref} | {kind} | {count[a]} | {count[b]} | {count['tie']} | {best[a]} | {best[b]} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
