"""``heli reproduce [--out DIR] [--quick]``, and ``heli reproduce --figure NAME
--from run.toml`` to redraw one figure. Registered through
``heli.cli._SUBCOMMANDS`` as ``heli.reproduce.cli:register``."""

from __future__ import annotations

import argparse
import time

from .judging.convergence import EXCLUDED
from .judging.lqr_pid import baseline_findings
from .judging.rules import MIN_ORDER
from .pipeline import regenerate_figure, reproduce
from .writing.design import design_column
from .writing.signals import summary_line
from .writing.timing import TARGET_S, time_by_set

__all__ = ["register"]


def _verdict_lines(outcome) -> list[str]:
    main = outcome.findings["main"]
    width = max(len(k) for k in main)
    return [f"  {k:<{width}}  {f.verdict:<14} {f.summary}" for k, f in main.items()]


def _design_lines(outcome) -> list[str]:
    width = max(len(k) for k in outcome.design_space)
    return [f"  {k:<{width}}  {design_column(outcome, k).replace('**', '')}"
            for k in outcome.design_space]


def _cmd_reproduce(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    if args.figure:
        runfile = args.source or f"{args.out}/run.toml"
        paths = regenerate_figure(args.figure, runfile, args.out, workers=args.workers,
                                   show_progress=args.verbose >= 1)
        print(f"wrote {', '.join(str(p) for p in paths)} from {runfile} "
              f"({time.perf_counter() - start:.1f} s)")
        return 0
    command = f"heli reproduce --out {args.out}" + (" --quick" if args.quick else "")
    outcome = reproduce(args.out, quick=args.quick, workers=args.workers, command=command,
                        show_progress=args.verbose >= 1)
    print(f"heli reproduce{' --quick' if args.quick else ''}: {len(outcome.store.plan.runs)} runs, "
          f"{len(outcome.figures)} figure files, report {outcome.out / 'REPORT.md'}")
    print("verdicts (Section IV, main run set):")
    print("\n".join(_verdict_lines(outcome)))
    if outcome.design_space:
        print("design space of the unstated options:")
        print("\n".join(_design_lines(outcome)))
    judged = [r for r in outcome.convergence if r.status not in EXCLUDED]
    low = sum(not r.passed for r in judged)
    conv = "pass" if not low else f"FAIL: {low} of {len(judged)} below {MIN_ORDER:g} (see REPORT.md)"
    print(f"order check (dt x 2, x 1, x 1/2, and x 1/4 for a low order): {conv}")
    print(summary_line(outcome))
    print("proposed vs LQR / PID after the fault: " + "; ".join(
        f"{name}: {f.verdict}" for name, f in baseline_findings(outcome.store).items()))
    for f in outcome.wind.values():  # Section V's wind (judging/wind.py)
        print(f"wind (Section V): {f.verdict}: {f.summary}")
    wall = time.perf_counter() - start
    target = "within" if wall <= TARGET_S else "OVER"
    print(f"wall time {wall:.1f} s (CPU {outcome.cpu_s:.1f} s), {target} the {TARGET_S:g} s target")
    if wall > TARGET_S:
        top = ", ".join(f"{name} {share}" for name, _, _, share in time_by_set(outcome)[:3])
        print(f"  dominated by the simulations; of the summed run seconds: {top}")
    return 0


def register(sub) -> None:
    """Add ``reproduce`` to the ``heli`` subparsers."""
    s = sub.add_parser(
        "reproduce", help="run every case of the paper: figures, metrics, claims audit",
        description="Run every simulation case of the paper (Section IV; Section V's settings as "
                    "simulations; hardware-faithful variants; other readings of the open "
                    "choices; a design space of the unstated options; an order check) and write figures, metrics.csv/.md, run.toml "
                    "and the claims audit REPORT.md into --out (docs/reproduce.md).")
    s.add_argument("--out", default="heli-results", help="output directory (default ./heli-results)")
    s.add_argument("--quick", action="store_true",
                   help="3 s horizons and fewer variants (for CI); writes the same files")
    s.add_argument("--workers", type=int, default=None, help="simulation threads (default: every core)")
    s.add_argument("--figure", metavar="NAME", default=None,
                   help="only redraw this figure from run.toml (see REPORT.md)")
    s.add_argument("--from", dest="source", metavar="RUN_TOML", default=None,
                   help="the run.toml for --figure (default: OUT/run.toml)")
    s.set_defaults(func=_cmd_reproduce)
