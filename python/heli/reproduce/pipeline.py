"""``reproduce()``: the four layers in order. Plan the runs (:mod:`.planning`);
run them, each reduced as it ends to its metrics and trajectory measures,
while the figures that draw whole runs are drawn beside (:mod:`.running`);
judge the claims on those numbers (:mod:`.judging`); write the report,
tables, figures and run.toml into one directory (:mod:`.writing`)."""

from __future__ import annotations

import logging
import os
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

from .. import __version__
from ..errors import HeliError
from ..io.extras import require
from ..io.paths import output_directory
from ..run.result import Result
from .judging.claims import audit
from .judging.convergence import order_rows
from .judging.design import judge, summarise
from .judging.outcome import Outcome
from .judging.wind import judge_wind
from .planning.assemble import plan
from .planning.cases import SECTION_IV_MAP, SECTION_V_MAP
from .planning.plan import Plan, Run
from .planning.machine import REPLAYED
from .running.machine import machine_measures
from .running.measures import measure
from .running.identification import start_identification
from .running.runner import progress, run_all
from .running.store import Store
from .writing.design import draw_design_figure
from .writing.figures import FIGURES, FigureSpec, draw
from .writing.networks import write_networks
from .writing.report import write_report
from .writing.real import draw_real_figure
from .writing.runfile import RunFile, load_runfile, write_runfile
from .writing.tables import row_of, write_csv, write_markdown
from .writing.twin import draw_twin_figure
from .writing.wind import draw_wind_figure

__all__ = ["reproduce", "regenerate_figure", "figure_inputs", "FILES"]

logger = logging.getLogger(__name__)

#: The extras the full command needs beyond heli's own dependencies (the
#: README's main command installs them).
NEEDS = ("identify",)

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


def _simulate(p: Plan, out: Path, workers: int | None, show_progress: bool | None,
              start: float) -> tuple[Store, list[Path], dict[str, float]]:
    """Run the plan, keeping each run's metrics and measures (and, until its
    figures are drawn, the whole result of a run a figure draws): the store,
    the figures' paths and the phases' seconds."""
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

    def keep(run: Run, result: Result, seconds: float) -> None:
        store.metrics[run.id] = result.metrics
        store.measures[run.id] = measure(result)
        if any(s in REPLAYED for s, _ in run.members):
            store.machine[run.id] = machine_measures(result)
        store.seconds[run.id] = seconds
        if run.id in needed:
            store.results[run.id] = result
        for name, inputs in list(waiting.items()):
            if all(rid in store.results for rid in inputs.values()):
                del waiting[name]
                drawing.append(painter.submit(
                    timed_draw, FIGURES[name], {k: store.results[r] for k, r in inputs.items()}))

    with ThreadPoolExecutor(max_workers=1) as painter:
        identifying = start_identification(painter) if "identified_twin" in p.sets else None
        run_all(p.runs.values(), keep, workers, show_progress, first=needed)
        phases = {"simulation": time.perf_counter() - start}
        logger.info("reproduce: simulations done in %.1f s; drawing the figures", phases["simulation"])
        paths: list[Path] = []
        with progress(len(drawing), "figures", "fig", show_progress) as update:
            for future in drawing:
                paths += future.result()
                update(1)
        store.identification = None if identifying is None else identifying.result()
    phases["figures (after the simulations)"] = time.perf_counter() - start - phases["simulation"]
    phases["figures (drawing, total)"] = sum(draw_seconds)
    store.results.clear()
    return store, paths, phases


def _judge(out: Path, store: Store, paths: list[Path], phases: dict[str, float]) -> Outcome:
    """Every claim on the run sets it applies to, the order check, the design space, the wind."""
    p = store.plan
    findings = {name: audit(store.lookup(name), SECTION_IV_MAP)
                for name, v in p.sets.items() if v.kind in ("baseline", "hardware", "reading")
                and name != "section_v"}
    findings_v = audit(store.lookup("section_v"), SECTION_V_MAP)
    convergence = order_rows(store.entry)
    variants = [v for v in p.sets.values() if v.kind == "design"]
    design = judge(store.lookup, lambda s, c: (s, c) in p.index, variants)
    outcome = Outcome(out, store, findings, findings_v, convergence, paths, design,
                      summarise(design, variants) if variants else {}, variants, phases=phases)
    outcome.wind = judge_wind(store)
    outcome.identification = store.identification
    return outcome


def _write(o: Outcome, command: str) -> None:
    """The metrics tables, run.toml, the figures drawn from the findings and networks.md."""
    p, out = o.store.plan, o.out
    rows = [row_of(rid, run.members, o.store.metrics[rid], run.scenario.simulation.t_end,
                   o.store.seconds[rid]) for rid, run in p.runs.items()]
    write_csv(out / "metrics.csv", rows)
    write_markdown(out / "metrics.md", rows, "Metrics of every run of `heli reproduce`")
    write_runfile(out / "run.toml", _runfile(p, command))
    if o.design_variants:
        o.figures += draw_design_figure(o, out)
    o.figures += draw_twin_figure(o, out)
    o.figures += draw_real_figure(o, out)
    o.figures += draw_wind_figure(o, out)
    write_networks(out / "networks.md", o)


def reproduce(out: str | os.PathLike = "heli-results", quick: bool = False,
              workers: int | None = None, show_progress: bool | None = None,
              command: str = "heli reproduce") -> Outcome:
    """Run every case and variant and write every output into ``out``.

    Parameters
    ----------
    out : str or os.PathLike, optional
        The output directory (created; its REPORT.md, figures, run.toml, ...).
    quick : bool, optional
        ``--quick``: fewer variants, 3 s runs.
    workers : int, optional
        Parallel runs; by default all cores.
    show_progress : bool, optional
        A progress bar (None: only on a terminal).
    command : str, optional
        The command line the report and run.toml record.

    Returns
    -------
    Outcome
        The audit: where it wrote, what it kept, what it found, how long it took.
    """
    start, cpu0 = time.perf_counter(), time.process_time()
    out = output_directory(out)
    p = plan(quick)
    if "identified_twin" in p.sets:
        # the identification of a real Aero 2 runs beside the simulations: a
        # missing scipy is said now, not after them
        for extra in NEEDS:
            require("heli reproduce (its identification of a real Aero 2)", extra)
    logger.info("reproduce%s: %d runs, %d figures, into %s", " --quick" if quick else "", len(p.runs),
                len(FIGURES), out)
    store, paths, phases = _simulate(p, out, workers, show_progress, start)
    outcome = _judge(out, store, paths, phases)
    _write(outcome, command)
    outcome.wall_s = time.perf_counter() - start
    outcome.cpu_s = time.process_time() - cpu0
    write_report(out / "REPORT.md", outcome)
    logger.info("reproduce: wrote %s in %.1f s wall", out / "REPORT.md", outcome.wall_s)
    return outcome


def regenerate_figure(name: str, runfile: str | os.PathLike, out: str | os.PathLike,
                      workers: int | None = None, show_progress: bool | None = None) -> list[Path]:
    """Redraw one figure from the scenarios of a run.toml (simulated afresh).

    Parameters
    ----------
    name : str
        A figure of ``heli reproduce``.
    runfile : str or os.PathLike
        The run.toml (:func:`load_runfile`).
    out : str or os.PathLike
        The directory to draw into.
    workers : int, optional
        Parallel runs.
    show_progress : bool, optional
        A progress bar (None: only on a terminal).

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    HeliError
        An unknown figure.
    FileError
        The run file cannot be read.
    """
    if name not in FIGURES:
        raise HeliError(f"unknown figure {name!r}; expected one of: {', '.join(FIGURES)}")
    rf = load_runfile(runfile)
    out = output_directory(out)
    inputs = rf.figures[name]
    runs = {rid: Run(rid, rf.runs[rid]) for rid in set(inputs.values())}
    results: dict[str, Result] = {}
    run_all(runs.values(), lambda run, result, s: results.__setitem__(run.id, result),
            workers, show_progress)
    return draw(FIGURES[name], {k: results[rid] for k, rid in inputs.items()}, out)
