"""``heli run``: the real-time loop from the command line, with a live status
line (stderr) and a summary at the end (stdout) read back from the log; and
``heli log export LOG --to parquet|csv|mat`` (:mod:`heli.realtime.export`)."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from ..cli import EXIT_INTERRUPTED, EXIT_TERMINATED, EXIT_UNSAFE_STOP  # every status: heli.cli.EXIT_STATUSES
from ..errors import HeliError, SafeStopError

__all__ = ["register"]


def _us(v: float | None) -> str:
    if v is None:
        return "n/a"
    us = v * 1e6
    return f"{us:.1f} us" if abs(us) < 10 else f"{us:.0f} us"


def _num(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.4g}"


def _status_printer(stream):
    tty = stream.isatty()
    last = [-1.0]

    def show(s) -> None:
        if not tty and s.t - last[0] < 1.0:
            return
        last[0] = s.t
        line = (f"t {s.t:7.2f} s  e ({s.error_theta:+.4f}, {s.error_psi:+.4f}) rad  "
                f"lambda_hat {s.lambda_hat:.3f}  u ({s.u1:+6.2f}, {s.u2:+6.2f}) V  overruns {s.overruns}")
        stream.write(("\r" + line) if tty else line + "\n")
        stream.flush()
    return show


def _summary(name: str, result) -> str:
    m, tm = result.metrics, result.timing
    lines = [f"{name}: {result.reason}, {tm['periods']} periods, t = {m['t_last']:.3f} s at "
             f"{tm['rate_hz']:g} Hz ({result.meta['backend']['name']}, {result.meta['pacing']})"]
    if not tm["periods"]:
        return lines[0]
    if m.get("diverged"):
        lines.append(f"  DIVERGED at t = {m['t_diverged']:.4g} s")
    elif m.get("tracking_rms_pre") is not None:
        pre, post = m["tracking_rms_pre"], m["tracking_rms_post"]
        lines.append(f"  tracking RMS before/after Tf  theta {_num(pre[0])}/{_num(post[0])} rad, "
                     f"psi {_num(pre[1])}/{_num(post[1])} rad")
        lines.append(f"  lambda_hat final {_num(m['lambda_hat_final'])}, settles within 2 % "
                     f"{_num(m['lambda_settle_time'])} s after Tf; peak |u| {_num(m['peak_u'][0])}, "
                     f"{_num(m['peak_u'][1])} V; peak written {_num(m['peak_u_applied'][0])}, "
                     f"{_num(m['peak_u_applied'][1])} V")
    pe, cp, wk = tm["period_error"], tm["compute"], tm["work"]
    lines.append(f"  period error p50 {_us(pe['p50'])}, p99 {_us(pe['p99'])}, max {_us(pe['max'])}; "
                 f"overruns {tm['overruns']}, missed periods {tm['missed_periods']}")
    lines.append(f"  compute per step p50 {_us(cp['p50'])}, p99 {_us(cp['p99'])}, max {_us(cp['max'])}; "
                 f"work per period p50 {_us(wk['p50'])}, p99 {_us(wk['p99'])}, max {_us(wk['max'])}")
    return "\n".join(lines)


def _stamp(path: str) -> tuple[int, int, int] | None:
    """What tells a file apart from itself before a run (None: no file)."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_ino, st.st_size, st.st_mtime_ns


def _backend(args: argparse.Namespace, scenario, clock=None):
    if args.backend == "quanser":
        from ..hardware.quanser import QuanserAero2

        backend = QuanserAero2(args.board, origin=(args.start_pitch, 0.0))
        backend.check_dependencies()  # before anything is printed, written or opened
        return backend
    from ..hardware.virtual import VirtualAero2

    # With a software dead zone the virtual machine has none of its own: O(u) acts once.
    extra = {} if clock is None else {"clock": clock.now}
    return VirtualAero2(scenario, position_noise=args.position_noise, rate_noise=args.rate_noise,
                        seed=args.seed, input_delay=args.input_delay,
                        dead_zone=not args.inject_dead_zone, history=1000, **extra)


def _clock(args: argparse.Namespace):
    """The simulated clock of ``--clock simulated`` (None: the host's)."""
    from ..errors import ConfigError
    from .simclock import SimulatedClock, parse_latency, parse_stalls

    if args.clock == "host":
        if args.jitter is not None or args.stalls is not None:
            raise ConfigError("jitter", args.jitter or args.stalls, "--jitter and --stalls need --clock simulated")
        return None
    if args.backend != "virtual":
        raise ConfigError("clock", args.clock, "--clock simulated needs --backend virtual")
    return SimulatedClock(parse_latency(args.jitter), parse_stalls(args.stalls), seed=args.seed)


def _cmd_run(args: argparse.Namespace) -> int:
    from ..cli import _scenario
    from ..io.paths import inside
    from .log import check_log_path, load_log
    from .loop import run
    from .safety import SafetyLimits

    scenario = _scenario(args.scenario)
    if args.tf is not None:
        scenario = scenario.with_({"fault.Tf": args.tf})
    name = scenario.name or Path(args.scenario).stem
    duration = args.duration if args.duration is not None else scenario.simulation.t_end
    log_path = args.log or str(inside(".", f"{name}-{time.strftime('%Y%m%d-%H%M%S')}.helilog"))
    check_log_path(log_path, overwrite=args.force)  # before the machine is touched
    before = _stamp(log_path)
    overrides = {}
    if args.voltage_limit is not None:
        overrides["voltage_limit"] = args.voltage_limit
    if args.watchdog is not None:
        overrides["watchdog_s"] = args.watchdog
    if args.no_overrun_budget:
        overrides["overrun_budget"] = None
    safety = SafetyLimits.for_scenario(scenario, **overrides)
    clock = _clock(args)
    backend = _backend(args, scenario, clock)
    status = None if args.quiet else _status_printer(sys.stderr)
    print(f"{name}: {args.backend} backend, {args.rate:g} Hz for {duration:g} s, log {log_path}",
          flush=True)
    failure: HeliError | None = None
    try:
        report = run(scenario, backend, duration, args.rate, log_path, safety=safety,
                     inject_dead_zone=args.inject_dead_zone, status=status,
                     realtime_priority=args.rt_priority, overwrite_log=args.force, clock=clock)
        reason = report.reason
    except HeliError as e:
        failure, reason = e, "error"
    if status is not None and sys.stderr.isatty():
        sys.stderr.write("\n")
    if _stamp(log_path) not in (None, before):  # this run wrote it
        try:
            print(_summary(name, load_log(log_path)))
            print(f"  log: {log_path}")
        except HeliError as e:  # a log cut short may not load: the failure says why
            failure = failure or e
    if isinstance(failure, SafeStopError):
        print(f"heli: SAFE STOP FAILED: {failure}", file=sys.stderr)
        return EXIT_UNSAFE_STOP
    if failure is not None:
        raise failure
    return {"interrupted": EXIT_INTERRUPTED, "terminated": EXIT_TERMINATED}.get(reason, 0)


def _cmd_log_export(args: argparse.Namespace) -> int:
    from .export import export_log

    print(f"wrote {export_log(args.log, args.to, args.out, force=args.force)}")  # a torn log: a warning
    return 0


def _register_log(sub) -> None:
    from .export import FORMATS

    s = sub.add_parser("log", help="work with run logs (.helilog): export",
                       description="Run logs written by `heli run` (docs/realtime.md, \"The log\").")
    actions = s.add_subparsers(dest="log_command", required=True)
    e = actions.add_parser("export", help="write a log's rows as Parquet, CSV or MATLAB .mat",
                           description="Write every row of a run log, one column per logged "
                           "signal, to Parquet (with units and the log's header), CSV or a "
                           "MATLAB .mat file (needs heli[mat]).")
    e.add_argument("log", help="the .helilog file")
    e.add_argument("--to", required=True, choices=tuple(FORMATS), help="output format")
    e.add_argument("--out", help="output file (default: the log's path with the format's suffix)")
    e.add_argument("--force", action="store_true", help="replace --out even if it is a run log")
    e.set_defaults(func=_cmd_log_export)


def register(sub) -> None:
    """Add ``heli run`` and ``heli log export`` to the ``heli`` command's subparsers."""
    s = sub.add_parser("run", help="run the controller in real time on an Aero 2 or the virtual one",
                       description="Run a preset or scenario file in real time (docs/realtime.md).")
    s.add_argument("scenario", help="preset name or scenario .toml")
    s.add_argument("--backend", choices=("virtual", "quanser"), default="virtual",
                   help="the virtual Aero 2 (default) or a Quanser Aero 2 through the HIL API")
    s.add_argument("--board", default="0",
                   help="HIL board id (default 0; Quanser Interactive Labs: 0@tcpip://localhost:18950)")
    s.add_argument("--rate", type=float, default=500.0, help="loop rate, Hz, 10 to 2000 (default 500)")
    s.add_argument("--duration", type=float, help="run time, s (default: the scenario's simulation.t_end)")
    s.add_argument("--log", help="log file (default: <name>-<date>-<time>.helilog here); "
                   "an existing file is refused unless --force")
    s.add_argument("--force", action="store_true", help="overwrite an existing --log file")
    s.add_argument("--tf", type=float, help="override the fault time fault.Tf, s")
    s.add_argument("--start-pitch", type=float, default=0.0, metavar="RAD",
                   help="quanser: the pitch at start-up, where the encoders are reset (rad, 0 = level; "
                   "-0.8585 for a body resting on its lower stop)")
    s.add_argument("--inject-dead-zone", action="store_true",
                   help="apply the scenario's saturation and dead zone (8) in software before the write")
    s.add_argument("--voltage-limit", type=float, help="rotor voltage limit, V (<= 24; default: the scenario's)")
    s.add_argument("--watchdog", type=float, metavar="S",
                   help="watchdog timeout, s, longer than one period and at most 1 (default 0.1): the motors "
                   "stop if the loop stalls this long")
    s.add_argument("--no-overrun-budget", action="store_true",
                   help="do not stop when the loop keeps overrunning")
    s.add_argument("--position-noise", type=float, default=0.0, help="virtual: angle noise std, rad")
    s.add_argument("--rate-noise", type=float, default=0.0, help="virtual: rate noise std, rad/s")
    s.add_argument("--input-delay", type=float, default=0.0, help="virtual: input delay, s")
    s.add_argument("--seed", type=int, default=0, help="virtual: noise seed (and the simulated clock's jitter)")
    s.add_argument("--clock", choices=("host", "simulated"), default="host",
                   help="host: real time (default); simulated: the same loop on a simulated clock, "
                   "as fast as the CPU allows (virtual backend only; docs/realtime.md)")
    s.add_argument("--jitter", metavar="DIST",
                   help="simulated clock: each wake-up late by a seeded draw, 'exponential:MEAN_S' or "
                   "'uniform:MAX_S' (at most 1 s)")
    s.add_argument("--stalls", metavar="P:S",
                   help="simulated clock: each wake-up stalls with probability P for S more seconds (S <= 10)")
    s.add_argument("--rt-priority", type=int, metavar="N",
                   help="run the loop under SCHED_FIFO at priority N (1-99; Linux, needs root or CAP_SYS_NICE)")
    s.add_argument("--quiet", action="store_true", help="no live status line")
    s.set_defaults(func=_cmd_run)
    _register_log(sub)
