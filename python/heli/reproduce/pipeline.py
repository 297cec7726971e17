"""``reproduce()``: plan the runs, simulate them, reduce each to its metrics
and trajectory measures, then write the figures, tables, run.toml and the
report into one directory."""

from __future__ import annotations

import logging
import os
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

from .. import __version__
from ..io.paths import output_directory
from ..run.result import Result
from .audit import SECTION_IV_MAP, SECTION_V_MAP
from .claims import audit
from .cases import Plan, plan
from .convergence import order_rows
from .design import judge, summarise
from .figures import FIGURES, FigureSpec, draw
from .measures import measure
from .outcome import Outcome, Store
from .runfile import RunFile, load_runfile, write_runfile
from .runner import progress, run_all
from .wind import draw_wind_figure, judge_wind

__all__ = ["reproduce", "regenerate_figure", "figure_inputs", "FILES"]

logger = logging.getLogger(__name__)

#: Files every run writes besides the figures.
FILES = ("REPORT.md", "metrics.csv", "metrics.md", "networks.md", "run.toml")


def figure_inputs(spec: FigureSpec, p: Plan) -> dict[str, str]:
    """Figure key (a case, or a run set for kind "variants") -> run id."""
    if spec.kind in ("variants", "signals"):
        return {s: p.index[(s, spec.cases[0])] for s in spec.sets if (s, spec.cases[0]) in p.index}
    return {c: p.index[(spec.run_set, c)] for c in spec.cases}


def _runfile(p: Plan, command: str) -> RunFile:
    return RunFile(
        version=__version__, command=command, quick=p.quick,
        runs={rid: run.scenario for rid, run in p.runs.items()},
        members={rid: list(run.members) for rid, run in p.runs.items()},
        figures={name: figure_inputs(spec, p) for name, spec in FIGURES.items()})


def reproduce(out: str | os.PathLike = "heli-results", quick: bool = False,
              workers: int | None = None, show_progress: bool | None = None,
              command: str = "heli reproduce") -> Outcome:
    """Run every case and variant and write every output into ``out``."""
    from .design_report import draw_design_figure
    from .twin import draw_twin_figure
    from .inert import write_networks
    from .report import write_report
    from .tables import row_of, write_csv, write_markdown

    start, cpu0 = time.perf_counter(), time.process_time()
    out = output_directory(out)
    p = plan(quick)
    needed = {rid for spec in FIGURES.values() for rid in figure_inputs(spec, p).values()}
    store = Store(p)

    # Figures are drawn on one thread as soon as their runs are in, while the
    # other runs simulate (the core releases the interpreter lock).
    waiting = {name: figure_inputs(spec, p) for name, spec in FIGURES.items()}
    drawing: list[Future] = []
    draw_seconds: list[float] = []

    def timed_draw(spec: FigureSpec, results: dict[str, Result]) -> list[Path]:
        t = time.perf_counter()
        paths = draw(spec, results, out)
        draw_seconds.append(time.perf_counter() - t)
        return paths

    def keep(run, result: Result, seconds: float) -> None:
        store.metrics[run.id] = result.metrics
        store.measures[run.id] = measure(result)
        store.seconds[run.id] = seconds
        if run.id in needed:
            store.results[run.id] = result
        for name, inputs in list(waiting.items()):
            if all(rid in store.results for rid in inputs.values()):
                del waiting[name]
                drawing.append(painter.submit(
                    timed_draw, FIGURES[name], {k: store.results[r] for k, r in inputs.items()}))

    logger.info("reproduce%s: %d runs, %d figures, into %s", " --quick" if quick else "", len(p.runs),
                len(FIGURES), out)
    with ThreadPoolExecutor(max_workers=1) as painter:
        run_all(p.runs.values(), keep, workers, show_progress, first=needed)
        phases = {"simulation": time.perf_counter() - start}
        logger.info("reproduce: simulations done in %.1f s; drawing the figures", phases["simulation"])
        paths: list[Path] = []
        with progress(len(drawing), "figures", "fig", show_progress) as update:
            for future in drawing:
                paths += future.result()
                update(1)
    phases["figures (after the simulations)"] = time.perf_counter() - start - phases["simulation"]
    phases["figures (drawing, total)"] = sum(draw_seconds)
    store.results.clear()

    findings = {name: audit(store.lookup(name), SECTION_IV_MAP)
                for name, v in p.sets.items() if v.kind in ("baseline", "hardware", "reading")
                and name != "section_v"}
    findings_v = audit(store.lookup("section_v"), SECTION_V_MAP)
    convergence = order_rows(store.entry)
    variants = [v for v in p.sets.values() if v.kind == "design"]
    design = judge(store.lookup, lambda s, c: (s, c) in p.index, variants)

    rows = [row_of(rid, run.members, store.metrics[rid], run.scenario.simulation.t_end,
                   store.seconds[rid]) for rid, run in p.runs.items()]
    write_csv(out / "metrics.csv", rows)
    write_markdown(out / "metrics.md", rows, "Metrics of every run of `heli reproduce`")
    write_runfile(out / "run.toml", _runfile(p, command))

    outcome = Outcome(out, store, findings, findings_v, convergence, paths, design,
                      summarise(design, variants) if variants else {}, variants, phases=phases)
    if variants:
        outcome.figures += draw_design_figure(outcome, out)
    outcome.figures += draw_twin_figure(outcome, out)
    outcome.wind = judge_wind(store)
    outcome.figures += draw_wind_figure(outcome, out)
    write_networks(out / "networks.md", outcome)
    outcome.wall_s = time.perf_counter() - start
    outcome.cpu_s = time.process_time() - cpu0
    write_report(out / "REPORT.md", outcome)
    logger.info("reproduce: wrote %s in %.1f s wall", out / "REPORT.md", outcome.wall_s)
    return outcome


def regenerate_figure(name: str, runfile: str | os.PathLike, out: str | os.PathLike,
                      workers: int | None = None, show_progress: bool | None = None) -> list[Path]:
    """Redraw one figure from the scenarios of a run.toml (simulated afresh)."""
    from .cases import Run

    if name not in FIGURES:
        from ..errors import HeliError

        raise HeliError(f"unknown figure {name!r}; expected one of: {', '.join(FIGURES)}")
    rf = load_runfile(runfile)
    out = output_directory(out)
    inputs = rf.figures[name]
    runs = {rid: Run(rid, rf.runs[rid]) for rid in set(inputs.values())}
    results: dict[str, Result] = {}
    run_all(runs.values(), lambda run, result, s: results.__setitem__(run.id, result),
            workers, show_progress)
    return draw(FIGURES[name], {k: results[rid] for k, rid in inputs.items()}, out)
