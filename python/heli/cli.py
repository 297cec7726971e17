"""The ``heli`` command line: the paper (``reproduce``), presets (``scenarios``,
``simulate``), the real-time loop and its logs (``run``, ``log export``) and
sweeps (``sweep``, ``plot-sweep``); ``-v`` shows progress on stderr."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import os
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import HeliError

__all__ = ["main", "configure_logging", "headless_matplotlib", "show_warning", "EXIT_STATUSES"]


def _scenario(spec: str):
    """A preset name or a path to a scenario TOML file (:func:`heli.config.presets.scenario_of`)."""
    from .config.presets import scenario_of

    return scenario_of(spec)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .config.presets import preset, presets

    for name in presets():
        print(f"{name:28s} {preset(name).description}")
    return 0


def _summary_lines(name: str, m: dict) -> list[str]:
    """The two lines ``heli simulate`` prints of a run's metrics."""
    if m.get("diverged"):
        return [f"{name}: DIVERGED at t = {m['t_diverged']:.4g} s"]
    fmt = lambda v: "n/a" if v is None else f"{v:.4g}"  # noqa: E731
    return [f"{name}: tracking RMS before/after Tf  theta {fmt(m['tracking_rms_pre'][0])}/"
            f"{fmt(m['tracking_rms_post'][0])} rad, psi {fmt(m['tracking_rms_pre'][1])}/"
            f"{fmt(m['tracking_rms_post'][1])} rad",
            f"{name}: lambda_hat final {fmt(m['lambda_hat_final'])}, settles within 2 % "
            f"{fmt(m['lambda_settle_time'])} s after Tf; peak |u| {fmt(m['peak_u'][0])}, "
            f"{fmt(m['peak_u'][1])} V"]


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .io.paths import inside, output_directory
    from .run.simulate import simulate

    if args.plot and not args.out:  # checked before the run, not after it
        raise HeliError("--plot needs --out DIR to write the figure into")
    scenario = _scenario(args.scenario)
    name = scenario.name or Path(args.scenario).stem
    out = output_directory(args.out) if args.out else None
    result = simulate(scenario)
    print("\n".join(_summary_lines(name, result.metrics)))
    if out is not None:
        from .io.atomic import atomic_paths

        files = [inside(out, f"{name}{suffix}") for suffix in
                 (".npz", ".toml", ".metrics.json", *((".png",) if args.plot else ()))]
        with atomic_paths(files) as tmps:  # the run's files are replaced as one set
            result.save(tmps[0])
            scenario.save(tmps[1])
            tmps[2].write_text(json.dumps(result.metrics, indent=2))
            if args.plot:
                headless_matplotlib()
                from .run.plotting import plot_result

                plot_result(result, tmps[3])
        print(f"wrote {out}/{name}.*")
    return 1 if result.diverged else 0


def _register_core(sub) -> None:
    s = sub.add_parser("scenarios", help="list the presets")
    s.set_defaults(func=_cmd_scenarios)
    s = sub.add_parser("simulate", help="simulate a preset or a scenario file")
    s.add_argument("scenario", help="preset name or scenario .toml")
    s.add_argument("--out", help="directory for the result (.npz), scenario (.toml) and metrics")
    s.add_argument("--plot", action="store_true", help="also write a figure (needs --out)")
    s.set_defaults(func=_cmd_simulate)


#: Modules that add subcommands: "module:function", the function taking the
#: subparsers object; imported when the command line is built.
_SUBCOMMANDS = (
    "heli.cli:_register_core",
    "heli.realtime.cli:register",
    "heli.sweep.cli:register",
    "heli.reproduce.cli:register",
    "heli.identify.cli:register",
)


def headless_matplotlib() -> None:
    """The command line draws into files only: matplotlib's Agg backend,
    selected before pyplot is imported. Only the command line calls this
    (the library never selects a backend); a process that has imported
    pyplot already (a notebook calling :func:`main`) keeps its backend."""
    if "matplotlib.pyplot" in sys.modules:
        return
    import matplotlib

    matplotlib.use("Agg")


class _Stderr(logging.StreamHandler):
    """A handler writing to whatever ``sys.stderr`` is when a record comes
    (so a captured or replaced stderr is followed, never a stale one)."""

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        pass


def show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A Python warning as the command line shows it: one line,
    ``heli: warning: <Category>: <message>`` on stderr (not the path and
    line of the heli module that issued it)."""
    text = " ".join(str(message).split())
    print(f"heli: warning: {category.__name__}: {text}", file=sys.stderr if file is None else file)


@contextmanager
def configure_logging(verbosity: int) -> Iterator[None]:
    """While the command runs, show the records of the ``heli`` logger on
    stderr: warnings and errors by default, ``-v`` info (progress), ``-vv``
    debug; and Python warnings as one line each (:func:`show_warning`). The
    library itself never configures handlers; the command line's is
    removed, and the level and warning display restored, when the command
    ends."""
    logger = logging.getLogger("heli")
    level, shown = logger.level, warnings.showwarning
    handler = _Stderr()
    handler.setFormatter(logging.Formatter("heli: %(levelname)s: %(name)s: %(message)s"))
    logger.setLevel({0: logging.WARNING, 1: logging.INFO}.get(verbosity, logging.DEBUG))
    logger.addHandler(handler)
    warnings.showwarning = show_warning
    try:
        yield
    finally:
        warnings.showwarning = shown
        logger.removeHandler(handler)
        logger.setLevel(level)


def _parser() -> argparse.ArgumentParser:
    from importlib import import_module

    from . import __version__

    p = argparse.ArgumentParser(prog="heli", description=__doc__, epilog="exit status: " + "; ".join(
        f"{code} = {meaning}" for code, meaning in EXIT_STATUSES) + ".")
    p.add_argument("--version", action="version", version=f"heli {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0,
                   help="show progress (-v) and diagnostics (-vv) on stderr")
    sub = p.add_subparsers(dest="command", required=True)
    for entry in _SUBCOMMANDS:
        module, function = entry.split(":")
        getattr(import_module(module), function)(sub)
    for command in sub.choices.values():  # -v after the command too: heli simulate X -v
        command.add_argument("-v", "--verbose", action="count", default=argparse.SUPPRESS,
                             help="show progress (-v) and diagnostics (-vv) on stderr")
    return p


#: The exit status of a command whose standard output was closed early
#: (``heli scenarios | head -1``): a Unix tool's, killed by SIGPIPE (128 + 13).
EXIT_BROKEN_PIPE = 141
#: ``heli run``: the safe stop could not confirm 0 V and the motors disabled;
#: a run ended by SIGINT / SIGTERM (the shell's 128 + signal number).
EXIT_UNSAFE_STOP, EXIT_INTERRUPTED, EXIT_TERMINATED = 3, 130, 143
#: Every exit status of ``heli`` and what it means (``heli --help``,
#: docs/cli.md, docs/realtime.md).
EXIT_STATUSES = (
    (0, "done"),
    (1, "heli simulate: the run diverged (its summary says when)"),
    (2, "an error, one line on stderr (heli: error: ...), or a usage error"),
    (EXIT_UNSAFE_STOP, "heli run: the safe stop could not confirm 0 V and the motors disabled "
                       "(the watchdog was left to cut them, docs/realtime.md)"),
    (EXIT_INTERRUPTED, "heli run: ended by Ctrl-C (SIGINT), after its safe stop"),
    (EXIT_TERMINATED, "heli run: ended by SIGTERM, after its safe stop"),
    (EXIT_BROKEN_PIPE, "its standard output was closed early (piped into head -1)"),
)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    with configure_logging(args.verbose):
        try:
            return args.func(args)
        except HeliError as e:
            print(f"heli: error: {e}", file=sys.stderr)
            return 2
        except BrokenPipeError:
            # the reader is gone: stop quietly, as Unix tools do; what is still
            # buffered goes nowhere, so the interpreter's exit does not complain
            with contextlib.suppress(OSError, ValueError):
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return EXIT_BROKEN_PIPE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
